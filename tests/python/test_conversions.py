"""Values of every Python kind reaching the parameters and the shapes: taken when they are
numbers of the field's kind (NumPy scalars, object arrays of numbers, long double and
uint64 arrays, converted), else refused with a TypeError/ValueError naming the field and the
value, never a crash or pybind11's bare "Unable to cast" (issue 11: D2, D9, D17, D19)."""

import fractions
import math
import pickle

import numpy as np
import pytest

import millipede as mp

V3 = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
TRI = [[0, 1, 2]]


# --- D19: NumPy scalars and other real numbers are numbers -----------------------------


@pytest.mark.parametrize("value", [np.int64(10), np.int32(10), np.uint8(10), np.int16(10), 10])
def test_integer_fields_take_numpy_integers(value):
    p = mp.MillipedeParams(segments=value)
    assert p.segments == 10 and type(p.segments) is int


@pytest.mark.parametrize(
    "value",
    [
        np.float32(0.002),
        np.float16(0.002),
        np.float64(0.002),
        np.longdouble(0.002),
        fractions.Fraction(1, 500),
        np.int64(2),
    ],
)
def test_float_fields_take_numpy_floats_and_real_numbers(value):
    p = mp.MillipedeParams(segment_mass=value)
    assert p.segment_mass == float(value) and type(p.segment_mass) is float
    w = mp.WorldParams(dt=np.float32(1e-3), seed=np.uint64(2**64 - 1), ground=np.bool_(False))
    assert (w.dt, w.seed, w.ground) == (float(np.float32(1e-3)), 2**64 - 1, False)


def test_a_property_takes_a_numpy_scalar_too():
    p = mp.MillipedeParams()
    p.segments = np.int64(12)
    p.segment_length = np.float32(0.02)
    assert (p.segments, p.segment_length) == (12, float(np.float32(0.02)))


@pytest.mark.parametrize(
    "field, value, error, words",
    [
        ("segment_mass", True, TypeError, "not a bool"),
        ("segment_mass", np.bool_(True), TypeError, "not a bool"),
        ("segments", True, TypeError, "not a bool"),
        ("segments", 10.0, TypeError, "float 10.0"),
        ("segments", np.float64(10), TypeError, "must be an int"),
        ("segment_mass", 1 + 2j, TypeError, "complex"),
        ("segment_mass", np.complex128(1), TypeError, "complex128"),
        ("segment_mass", "0.002", TypeError, "str '0.002'"),
        ("segment_mass", None, TypeError, "NoneType None"),
        ("segment_mass", [0.002], TypeError, "list [0.002]"),
        ("segment_mass", np.array([0.002]), TypeError, "not an array"),
        ("legs", 1, TypeError, "must be a bool"),
        ("legs", "yes", TypeError, "str 'yes'"),
    ],
)
def test_wrong_kinds_are_refused_naming_the_field_and_the_value(field, value, error, words):
    with pytest.raises(error) as e:
        mp.MillipedeParams(**{field: value})
    assert f"MillipedeParams.{field}" in str(e.value) and words in str(e.value)
    p = mp.MillipedeParams()
    with pytest.raises(error) as e:
        setattr(p, field, value)
    assert f"MillipedeParams.{field}" in str(e.value)
    assert p == mp.MillipedeParams()  # the old value is kept


def test_world_params_refuse_wrong_kinds_naming_the_field():
    for field, value in [
        ("integrator", 2),
        ("integrator", None),
        ("seed", -1),
        ("seed", 2**64),
        ("dt", "1e-3"),
        ("ground", 0),
        ("seed", 1.5),
    ]:
        with pytest.raises((TypeError, ValueError)) as e:
            mp.WorldParams(**{field: value})
        assert f"WorldParams.{field}" in str(e.value), (field, value, str(e.value))


# --- D17: overflowing ints, text for vectors: errors naming the field, never RuntimeError


def test_an_int_beyond_a_float_is_a_value_error_naming_the_field():
    with pytest.raises(ValueError) as e:
        mp.MillipedeParams(segment_length=10**400)
    assert "MillipedeParams.segment_length" in str(e.value) and "401 chars" in str(e.value)
    with pytest.raises(ValueError) as e:
        mp.MillipedeParams(segments=2**31)
    assert "MillipedeParams.segments" in str(e.value) and str(2**31) in str(e.value)
    with pytest.raises(ValueError) as e:
        mp.Sphere(center=(0, 0, 0), radius=-(10**400))
    assert "Sphere.radius" in str(e.value)


def test_positional_arguments_and_unknown_names_are_type_errors_saying_so():
    with pytest.raises(TypeError, match="keyword arguments only"):
        mp.MillipedeParams(20)
    with pytest.raises(TypeError, match="keyword arguments only"):
        mp.WorldParams().replace(1e-3)
    with pytest.raises(TypeError, match="unexpected keyword argument 'segmnets'"):
        mp.MillipedeParams(segmnets=3)


@pytest.mark.parametrize(
    "make, field, words",
    [
        (lambda: mp.Box(center="abc", half_extents=(1, 1, 1)), "Box.center", "str 'abc'"),
        (lambda: mp.Box(center=b"abc", half_extents=(1, 1, 1)), "Box.center", "not text"),
        (lambda: mp.Box(center=(0, 0), half_extents=(1, 1, 1)), "Box.center", "3 values, not 2"),
        (lambda: mp.Box(center=(0, 0, 0), half_extents=[[1, 1, 1]]), "Box.half_extents", "not 1"),
        (lambda: mp.Box(center=(0, None, 0), half_extents=(1, 1, 1)), "Box.center[1]", "None"),
        (lambda: mp.Box(center=(0, 0, 0), half_extents=(1, 1, 1j)), "Box.half_extents[2]", "complex"),
        (lambda: mp.Box(center=np.zeros((3, 1)), half_extents=(1, 1, 1)), "Box.center", "1-D"),
        (lambda: mp.Box(center={1, 2, 3}, half_extents=(1, 1, 1)), "Box.center", "set"),
        (lambda: mp.Box(center=(0, 0, 0), half_extents=(1, 1, 1), yaw="x"), "Box.yaw", "str 'x'"),
        (lambda: mp.Box(center=(0, 0, 0), half_extents=(1, 1, 1), yaw=10**400), "Box.yaw", "401 chars"),
        (lambda: mp.Sphere(center=(0, 0, 0), radius=None), "Sphere.radius", "None"),
        (lambda: mp.Sphere(center=(0, 0, 0), radius=True), "Sphere.radius", "bool"),
        (lambda: mp.Cylinder(center=(0, 0, 0), radius=1, height=[1]), "Cylinder.height", "list"),
        (lambda: mp.Cylinder(center=5, radius=1, height=1), "Cylinder.center", "int 5"),
        (lambda: mp.signed_distance(mp.Sphere(center=(0, 0, 0), radius=1), "abc"), "point", "str 'abc'"),
        (lambda: mp.signed_distance("sphere", (0, 0, 0)), "shape", "str 'sphere'"),
    ],
)
def test_shape_arguments_of_the_wrong_kind_name_the_field_and_the_value(make, field, words):
    with pytest.raises((TypeError, ValueError)) as e:
        make()
    assert field in str(e.value) and words in str(e.value), str(e.value)


def test_shapes_take_numpy_scalars_and_arrays():
    b = mp.Box(center=np.array([0, 0, 1], dtype=np.int8), half_extents=[np.float32(0.5)] * 3, yaw=np.float16(1))
    assert b.center.tolist() == [0, 0, 1] and b.half_extents.tolist() == [0.5] * 3 and b.yaw == 1.0
    d, _ = mp.signed_distance(mp.Sphere(center=(0, 0, 0), radius=np.int64(1)), np.array([2.0, 0, 0]))
    assert d == 1.0


# --- D2 / D19: Mesh arrays of any dtype ------------------------------------------------


@pytest.mark.parametrize("dtype", [np.longdouble, np.float16, np.float32, np.int8, np.uint64, object])
def test_mesh_vertices_of_any_real_dtype_are_converted(dtype):
    m = mp.Mesh(vertices=V3.astype(dtype), triangles=TRI)
    assert m.vertices.dtype == np.float64 and (m.vertices == V3).all()


@pytest.mark.parametrize("dtype", [np.uint64, np.uint8, np.int8, np.int16, np.uint32, object])
def test_mesh_triangles_of_any_integer_dtype_are_converted(dtype):
    m = mp.Mesh(vertices=V3, triangles=np.array(TRI).astype(dtype))
    assert m.triangles.tolist() == TRI


def test_a_mesh_from_object_arrays_of_numbers():
    v = np.array([[0, 0.0, fractions.Fraction(0)], [1, 0, 0], [np.float32(0), 1, 0]], dtype=object)
    m = mp.Mesh(vertices=v, triangles=np.array([[0, np.int64(1), 2]], dtype=object))
    assert (m.vertices == V3).all() and m.triangles.tolist() == TRI


@pytest.mark.parametrize(
    "vertices, triangles, field, words",
    [
        (V3.astype(complex), TRI, "Mesh.vertices", "complex128"),
        (V3.astype(bool), TRI, "Mesh.vertices", "bool"),
        (V3.astype(str), TRI, "Mesh.vertices", "<U"),
        (V3.astype("datetime64[s]"), TRI, "Mesh.vertices", "datetime64"),
        (np.array([[0, 0, None], [1, 0, 0], [0, 1, 0]], dtype=object), TRI, "Mesh.vertices[0][2]", "None"),
        (np.array([[0, 0, "a"], [1, 0, 0], [0, 1, 0]], dtype=object), TRI, "Mesh.vertices[0][2]", "str 'a'"),
        (np.array([[0, 0, 1j], [1, 0, 0], [0, 1, 0]], dtype=object), TRI, "Mesh.vertices[0][2]", "complex"),
        (np.full((3, 3), np.longdouble("1e4000")), TRI, "Mesh.vertices", ""),
        ([[0, 0], [1, 0, 0], [0, 1, 0]], TRI, "Mesh.vertices", "list"),
        ("abc", TRI, "Mesh.vertices", "not text"),
        (V3, np.array([[0, 2**63 + 5, 2]], dtype=np.uint64), "Mesh.triangles[0][1]", str(2**63 + 5)),
        (V3, np.array([[0, 1, 2]], dtype=object) * 10**30, "Mesh.triangles[0][1]", str(10**30)),
        (V3, np.array([[0, 1, 2.0]], dtype=object), "Mesh.triangles[0][2]", "float 2.0"),
        (V3, np.array([[0, 1, True]], dtype=object), "Mesh.triangles[0][2]", "bool"),
        (V3, np.array(TRI, dtype=bool), "Mesh.triangles", "bool"),
        (V3, np.array(TRI, dtype=complex), "Mesh.triangles", "complex128"),
        (V3, np.array(TRI, dtype=np.longdouble), "Mesh.triangles", "float128"),
        (V3, None, "Mesh.triangles", "shape ()"),
    ],
)
def test_mesh_arrays_that_do_not_convert_are_refused_naming_the_field_and_the_dtype(vertices, triangles, field, words):
    with pytest.raises((TypeError, ValueError)) as e:
        mp.Mesh(vertices=vertices, triangles=triangles)
    assert field in str(e.value) and words in str(e.value), str(e.value)


# --- D9: unpickled values are validated ------------------------------------------------


@pytest.mark.parametrize(
    "field, value", [("segments", 1), ("segment_mass", -1.0), ("segment_length", math.nan), ("standing_height", 1.0)]
)
def test_unpickled_params_are_validated(field, value):
    state = mp.MillipedeParams().to_dict()
    state[field] = value
    p = mp.MillipedeParams.__new__(mp.MillipedeParams)
    with pytest.raises(ValueError) as e:
        p.__setstate__(state)
    assert f"MillipedeParams.{field}" in str(e.value)
    # the same through pickle: a tampered pickle is refused on loading
    good = pickle.dumps(mp.MillipedeParams(**{field: getattr(mp.MillipedeParams(), field)}))
    reduced = mp.MillipedeParams().__reduce_ex__(2)
    tampered = pickle.dumps((reduced[0], reduced[1], state))
    assert pickle.loads(good) == mp.MillipedeParams()
    func, args, st = pickle.loads(tampered)
    with pytest.raises(ValueError, match=f"MillipedeParams.{field}"):
        func(*args).__setstate__(st)


def test_unpickled_world_params_are_validated_and_a_state_must_be_a_dict():
    state = mp.WorldParams().to_dict() | {"dt": -1.0}
    with pytest.raises(ValueError, match="WorldParams.dt"):
        mp.WorldParams.__new__(mp.WorldParams).__setstate__(state)
    with pytest.raises(TypeError, match="takes a dict"):
        mp.WorldParams.__new__(mp.WorldParams).__setstate__([("dt", 1e-3)])
    with pytest.raises(TypeError, match="field names must be str"):
        mp.WorldParams.__new__(mp.WorldParams).__setstate__({1: 2})


def test_unpickled_shapes_name_the_field():
    with pytest.raises(TypeError, match=r"Box.center\[0\]"):
        mp.Box.__new__(mp.Box).__setstate__((("a", 0, 0), (1, 1, 1), 0.0))
    with pytest.raises(TypeError, match="Sphere.__setstate__ takes a tuple of 2"):
        mp.Sphere.__new__(mp.Sphere).__setstate__((1,))
    with pytest.raises(ValueError, match=r"Mesh.triangles\[0\]\[2\]"):
        mp.Mesh.__new__(mp.Mesh).__setstate__((V3, np.array([[0, 1, 5]])))


# --- pickling at every protocol (protocols 0 and 1 aborted the process) ----------------


@pytest.mark.parametrize("protocol", range(pickle.HIGHEST_PROTOCOL + 1))
def test_every_value_type_pickles_at_every_protocol(protocol):
    values = [
        mp.MillipedeParams(segments=7),
        mp.WorldParams(seed=3),
        mp.Box(center=(1, 2, 3), half_extents=(1, 1, 1)),
        mp.Sphere(center=(0, 0, 0), radius=2),
        mp.Cylinder(center=(0, 0, 0), radius=1, height=2),
        mp.Mesh(vertices=V3, triangles=TRI),
    ]
    for v in values:
        back = pickle.loads(pickle.dumps(v, protocol))
        assert type(back) is type(v) and repr(back) == repr(v)
    # a World (and a Millipede, with its world) pickles as its spec and state (millipede.spec)
    w = mp.World()
    m = w.add_millipede()
    w.step(3)
    assert pickle.loads(pickle.dumps(w, protocol)).get_state() == w.get_state()
    back = pickle.loads(pickle.dumps(m, protocol))
    assert back.index == 0 and back.world.get_state() == w.get_state()
    # a Recorder is a live buffer of its world: it is saved with rec.save(path), not pickled
    with pytest.raises(TypeError, match="cannot pickle"):
        pickle.dumps(w.add_recorder(), protocol)


@pytest.mark.parametrize("point, index", [((0.0, math.inf, 0.0), 1), ((math.nan, 0, 0), 0), ((0, 0, -math.inf), 2)])
def test_signed_distance_refuses_a_point_that_is_not_finite(point, index):
    # it gave inf and a normal of nan
    with pytest.raises(ValueError, match=rf"point\[{index}\] must be finite"):
        mp.signed_distance(mp.Sphere(center=(0, 0, 0), radius=0.1), point)
