#pragma once
/// \file millipede.hpp
/// The public face of the library: include this one header.
///
///   millipede::World world;                       // default WorldParams
///   auto& m = world.add_millipede(millipede::MillipedeParams{});
///   world.step(1000);                             // one simulated second at dt = 1 ms
///   auto head = m.positions().row(0);

#include "millipede/batch.hpp"
#include "millipede/errors.hpp"
#include "millipede/params.hpp"
#include "millipede/shapes.hpp"
#include "millipede/version.hpp"
#include "millipede/world.hpp"
