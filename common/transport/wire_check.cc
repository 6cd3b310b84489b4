#include "common/transport/wire_check.h"

#include <cstring>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

// The send-side size check of every sgad message type, generated from the .lcm files.
#include "sgad/wire_sizes.inc"

namespace sgad {
namespace {

enum class Kind : uint8_t { kInt8, kInt16, kInt32, kInt64, kFloat, kDouble, kBool, kByte, kString, kStruct };

struct FieldSpec {
  const char* name;
  Kind kind;
  int struct_index;     // kStruct: index into kStructs; else -1
  int num_dims;         // 0 (scalar), 1 or 2
  int dim_field[2];     // index of the earlier field holding each length, -1 for a constant
  int64_t dim_const[2]; // constant length where dim_field is -1
  int64_t cap;          // strings: most characters; length fields: largest value; -1 none
};

struct StructSpec {
  const char* name;
  const FieldSpec* fields;
  int num_fields;
};

#include "sgad/wire_schema.inc"

/// Encoded size of one element of a fixed-size kind, bytes; 0 for strings and structs.
int64_t FixedSize(Kind kind) {
  switch (kind) {
    case Kind::kInt8: case Kind::kBool: case Kind::kByte: return 1;
    case Kind::kInt16: return 2;
    case Kind::kInt32: case Kind::kFloat: return 4;
    case Kind::kInt64: case Kind::kDouble: return 8;
    default: return 0;
  }
}

/// Smallest encoded size of one element of `spec`, bytes (strings: length and NUL).
int64_t MinSize(const StructSpec& spec);

int64_t MinSize(const FieldSpec& f) {
  int64_t one = FixedSize(f.kind);
  if (f.kind == Kind::kString) one = 5;
  if (f.kind == Kind::kStruct) one = MinSize(kStructs[f.struct_index]);
  return one;
}

int64_t MinSize(const StructSpec& spec) {
  int64_t total = 0;
  for (int i = 0; i < spec.num_fields; ++i) {
    if (spec.fields[i].num_dims == 0) total += MinSize(spec.fields[i]);
  }
  return total;
}

const StructSpec* FindStruct(const char* type_name) {
  const std::string full = std::string("sgad.") + type_name;
  for (const StructSpec& s : kStructs) {
    if (full == s.name || std::strcmp(type_name, s.name) == 0) return &s;
  }
  return nullptr;
}

/// Walks encoded bytes against a schema; the first problem stops it.
class Walker {
 public:
  Walker(const uint8_t* data, size_t size, const char* type) : data_(data), size_(size), type_(type) {}

  bool Fail(const std::string& field, const char* kind, const std::string& detail) {
    problem_.key = fmt::format("{}.{}: {}", type_, field, kind);
    problem_.message = fmt::format("{}.{}: {}", type_, field, detail);
    return false;
  }

  int64_t left() const { return static_cast<int64_t>(size_ - pos_); }

  bool ReadBig(int bytes, uint64_t* value) {
    if (left() < bytes) return false;
    uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v = (v << 8) | data_[pos_ + i];
    pos_ += static_cast<size_t>(bytes);
    *value = v;
    return true;
  }

  bool Hash(int64_t expected) {
    uint64_t v = 0;
    if (!ReadBig(8, &v)) {
      return Fail("fingerprint", "truncated", fmt::format("{} bytes, fewer than the 8 of a fingerprint", size_));
    }
    if (static_cast<int64_t>(v) != expected) {
      return Fail("fingerprint", "mismatch",
                  fmt::format("fingerprint {:#018x} is not {:#018x}", v, static_cast<uint64_t>(expected)));
    }
    return true;
  }

  bool String(const std::string& field, int64_t cap) {
    const size_t at = pos_;
    uint64_t raw = 0;
    if (!ReadBig(4, &raw)) return Fail(field, "truncated", "string length truncated");
    const int64_t len = static_cast<int32_t>(static_cast<uint32_t>(raw));
    if (lengths_) lengths_->push_back({field, at, 4, len, true});
    if (len < 1) {
      return Fail(field, "bad string length",
                  fmt::format("string length {} (must count its NUL, so at least 1)", len));
    }
    if (cap >= 0 && len - 1 > cap) {
      return Fail(field, "string over cap", fmt::format("string of {} characters over the cap {}", len - 1, cap));
    }
    if (len > left()) {
      return Fail(field, "string past end", fmt::format("string length {} with {} bytes left", len, left()));
    }
    if (data_[pos_ + static_cast<size_t>(len) - 1] != 0) {
      return Fail(field, "string not terminated", "string does not end in NUL");
    }
    pos_ += static_cast<size_t>(len);
    return true;
  }

  bool Struct(const StructSpec& spec, const std::string& prefix) {
    std::vector<int64_t> values(static_cast<size_t>(spec.num_fields), 0);
    for (int i = 0; i < spec.num_fields; ++i) {
      const FieldSpec& f = spec.fields[i];
      const std::string field = prefix + f.name;
      int64_t count = 1;
      for (int d = 0; d < f.num_dims; ++d) {
        const int64_t n = f.dim_field[d] >= 0 ? values[static_cast<size_t>(f.dim_field[d])] : f.dim_const[d];
        const char* length_name = f.dim_field[d] >= 0 ? spec.fields[f.dim_field[d]].name : "constant";
        if (n < 0) {
          return Fail(field, "negative length", fmt::format("negative length {} = {}", prefix + length_name, n));
        }
        const int64_t cap = f.dim_field[d] >= 0 ? spec.fields[f.dim_field[d]].cap : -1;
        if (cap >= 0 && n > cap) {
          return Fail(field, "length over cap",
                      fmt::format("length {} = {} over the cap {}", prefix + length_name, n, cap));
        }
        count *= n;  // each factor is capped (or a small constant), so no overflow
      }
      const int64_t one = MinSize(f);
      if (one > 0 && count > left() / one) {
        return Fail(field, "array past end",
                    fmt::format("{} element(s) of at least {} bytes with {} bytes left", count, one, left()));
      }
      if (f.kind == Kind::kString) {
        for (int64_t k = 0; k < count; ++k) {
          if (!String(field, f.cap)) return false;
        }
      } else if (f.kind == Kind::kStruct) {
        for (int64_t k = 0; k < count; ++k) {
          if (!Struct(kStructs[f.struct_index], field + ".")) return false;
        }
      } else {
        const int64_t bytes = FixedSize(f.kind);
        if (f.num_dims == 0) {
          const size_t at = pos_;
          uint64_t raw = 0;
          if (!ReadBig(static_cast<int>(bytes), &raw)) return Fail(field, "truncated", "field truncated");
          switch (f.kind) {
            case Kind::kInt8: values[static_cast<size_t>(i)] = static_cast<int8_t>(raw); break;
            case Kind::kInt16: values[static_cast<size_t>(i)] = static_cast<int16_t>(raw); break;
            case Kind::kInt32: values[static_cast<size_t>(i)] = static_cast<int32_t>(raw); break;
            case Kind::kInt64: values[static_cast<size_t>(i)] = static_cast<int64_t>(raw); break;
            default: break;
          }
          if (lengths_ && f.cap >= 0) {
            lengths_->push_back({field, at, static_cast<int>(bytes), values[static_cast<size_t>(i)], false});
          }
          if (f.cap >= 0 && values[static_cast<size_t>(i)] < 0) {
            return Fail(field, "negative length", fmt::format("negative length {}", values[static_cast<size_t>(i)]));
          }
          if (f.cap >= 0 && values[static_cast<size_t>(i)] > f.cap) {
            return Fail(field, "length over cap",
                        fmt::format("length {} over the cap {}", values[static_cast<size_t>(i)], f.cap));
          }
        } else {
          pos_ += static_cast<size_t>(count * bytes);  // checked against left() above
        }
      }
    }
    return true;
  }

  bool Done() {
    if (pos_ != size_) {
      return Fail("(end)", "trailing bytes", fmt::format("{} trailing bytes after the message", size_ - pos_));
    }
    return true;
  }

  WireProblem& problem() { return problem_; }
  void RecordLengths(std::vector<WireLength>* lengths) { lengths_ = lengths; }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  const char* type_;
  WireProblem problem_;
  std::vector<WireLength>* lengths_ = nullptr;
};

}  // namespace

bool CheckWire(const uint8_t* data, size_t size, int64_t hash, const char* type_name, WireProblem* problem) {
  const StructSpec* spec = FindStruct(type_name);
  if (spec == nullptr) throw std::logic_error(fmt::format("no wire schema for LCM type '{}'", type_name));
  if (data == nullptr && size > 0) throw std::logic_error("CheckWire: null data with a non-zero size");
  Walker walker(data, size, type_name);
  const bool ok = walker.Hash(hash) && walker.Struct(*spec, "") && walker.Done();
  if (!ok && problem != nullptr) *problem = std::move(walker.problem());
  return ok;
}

std::vector<WireLength> WireLengths(const uint8_t* data, size_t size, int64_t hash, const char* type_name) {
  const StructSpec* spec = FindStruct(type_name);
  if (spec == nullptr) throw std::logic_error(fmt::format("no wire schema for LCM type '{}'", type_name));
  std::vector<WireLength> lengths;
  Walker walker(data, size, type_name);
  walker.RecordLengths(&lengths);
  if (!(walker.Hash(hash) && walker.Struct(*spec, "") && walker.Done())) {
    throw std::invalid_argument(walker.problem().message);
  }
  return lengths;
}

template <typename Msg>
std::string WireSizeProblem(const Msg& msg) {
  const std::string problem = wire_size_internal::WireSizeProblemOf(msg);
  return problem.empty() ? problem : std::string(Msg::getTypeName()) + "." + problem;
}

#define SGAD_INSTANTIATE_WIRE_SIZE_PROBLEM(T) template std::string WireSizeProblem<T>(const T&);
SGAD_WIRE_SIZE_TYPES(SGAD_INSTANTIATE_WIRE_SIZE_PROBLEM)
#undef SGAD_INSTANTIATE_WIRE_SIZE_PROBLEM

bool HasWireSchema(const char* type_name) { return FindStruct(type_name) != nullptr; }

int64_t WireCap(const char* type_name, const char* field) {
  const StructSpec* spec = FindStruct(type_name);
  if (spec == nullptr) throw std::out_of_range(fmt::format("no wire schema for LCM type '{}'", type_name));
  for (int i = 0; i < spec->num_fields; ++i) {
    if (std::strcmp(spec->fields[i].name, field) == 0) return spec->fields[i].cap;
  }
  throw std::out_of_range(fmt::format("LCM type '{}' has no field '{}'", type_name, field));
}

}  // namespace sgad
