#pragma once
// The state blob of World::get_state / set_state: a small, versioned binary format.
//
//   "MLPD" magic, u32 format version, u32 byte-order mark
//   WorldParams fields, u32 millipede count, per millipede: MillipedeParams fields and
//   pinned flags                                          -> the configuration
//   i64 step count, 4 x u64 random stream, per millipede: x, v, heading -> the state
//   u32 CRC-32C of every byte before it                   -> damage is refused
//
// Parameters are written field by field from their fields() lists, so that set_state
// can name the first field in which a blob's configuration differs from the world's.

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

#include "util/validate.hpp"

namespace millipede {

class BlobWriter {
 public:
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  void put_bytes(const void* data, std::size_t size) { out_.append(static_cast<const char*>(data), size); }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

class BlobReader {
 public:
  explicit BlobReader(const std::string& in) : in_(in) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T value;
    get_bytes(&value, sizeof(T));
    return value;
  }
  void get_bytes(void* data, std::size_t size) {
    if (size > in_.size() - pos_) {
      throw std::invalid_argument("state: blob is truncated (" + std::to_string(in_.size()) +
                                  " bytes); it is not a complete millipede state");
    }
    std::memcpy(data, in_.data() + pos_, size);
    pos_ += size;
  }
  bool at_end() const { return pos_ == in_.size(); }
  std::size_t remaining() const { return in_.size() - pos_; }
  // Reads a count of records of at least `record_bytes` each, refused before anything is
  // sized from it if the blob cannot hold that many.
  std::size_t get_count(std::size_t record_bytes, const char* what) {
    const auto count = get<std::uint32_t>();
    if (record_bytes > 0 && count > remaining() / record_bytes) {
      throw std::invalid_argument(std::string("state: the blob's count of ") + what + " (" + std::to_string(count) +
                                  ") does not fit in its remaining " + std::to_string(remaining()) + " bytes");
    }
    return count;
  }

 private:
  const std::string& in_;
  std::size_t pos_ = 0;
};

template <class P>
void write_params(BlobWriter& w, const P& p) {
  P::fields([&](const char*, auto member, const char*) { w.put(p.*member); });
}

// Reads parameters of type P and throws std::invalid_argument naming the first field that
// differs from `current` ("state: MillipedeParams.segments is 10 in the blob but 20 in
// this world").
template <class P>
void expect_params(BlobReader& r, const P& current, const std::string& what) {
  P::fields([&](const char* name, auto member, const char*) {
    using T = std::decay_t<decltype(current.*member)>;
    const T stored = r.template get<T>();
    if (std::memcmp(&stored, &(current.*member), sizeof(T)) != 0) {
      std::string a, b;
      if constexpr (std::is_enum_v<T>) {
        a = check::show(static_cast<std::int64_t>(stored));
        b = check::show(static_cast<std::int64_t>(current.*member));
      } else {
        a = check::show(stored);
        b = check::show(current.*member);
      }
      throw std::invalid_argument("state: " + what + "." + name + " is " + a + " in the blob but " + b +
                                  " in this world: the blob comes from another configuration");
    }
  });
}

}  // namespace millipede
