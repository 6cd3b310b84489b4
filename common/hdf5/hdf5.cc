#include "common/hdf5/hdf5.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <functional>
#include <initializer_list>
#include <utility>

#include "common/check/check.h"

namespace sgad::hdf5 {
namespace {

/// Switches HDF5's automatic error printing off for its lifetime and restores it after.
/// Scoped per call, so nested uses restore in order.
class Quiet {
 public:
  Quiet() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~Quiet() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  Quiet(const Quiet&) = delete;
  Quiet& operator=(const Quiet&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

herr_t InnermostCause(unsigned n, const H5E_error2_t* err, void* out) {
  if (n == 0 && err != nullptr && err->desc != nullptr) *static_cast<std::string*>(out) = err->desc;
  return 0;
}

/// Throws Error(`where` + what failed), with HDF5's innermost reason when it has one.
[[noreturn]] void Fail(const std::string& where, const std::string& what) {
  std::string cause;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, InnermostCause, &cause);
  H5Eclear2(H5E_DEFAULT);
  std::string message = where + ": " + what;
  if (!cause.empty()) message += " (HDF5: " + cause + ")";
  throw Error(message);
}

/// A link-creation property list that creates missing parent groups.
Id ParentsCreatingLcpl() {
  Id lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  if (lcpl.valid()) H5Pset_create_intermediate_group(lcpl.get(), 1);
  return lcpl;
}

/// The h5py boolean type: enum {FALSE = 0, TRUE = 1} over int8.
Id BoolType() {
  Id type(H5Tenum_create(H5T_NATIVE_INT8), H5Tclose);
  const int8_t f = 0, t = 1;
  H5Tenum_insert(type.get(), "FALSE", &f);
  H5Tenum_insert(type.get(), "TRUE", &t);
  return type;
}

std::string JoinPath(const std::string& parent, const std::string& name) {
  if (!name.empty() && name[0] == '/') return name;
  if (parent.empty() || parent == "/") return "/" + name;
  return parent + "/" + name;
}

size_t Elements(const std::vector<hsize_t>& shape) {
  size_t n = 1;
  for (hsize_t d : shape) n *= static_cast<size_t>(d);
  return n;
}

}  // namespace

Id& Id::operator=(Id&& other) noexcept {
  if (this != &other) {
    reset();
    id_ = other.id_;
    close_ = other.close_;
    other.id_ = -1;
  }
  return *this;
}

void Id::reset() {
  if (id_ >= 0 && close_ != nullptr) {
    Quiet quiet;
    close_(id_);
  }
  id_ = -1;
}

// ---- Group: structure ----

std::string Group::Where(const std::string& name) const {
  return file_ + ": " + (name.empty() ? path_ : JoinPath(path_, name));
}

bool Group::Exists(const std::string& name) const {
  Quiet quiet;
  if (name.empty() || name == "/") return true;
  // Each prefix: H5Lexists fails on a missing intermediate group.
  const size_t first = name[0] == '/' ? 1 : 0;
  for (size_t pos = name.find('/', first);; pos = name.find('/', pos + 1)) {
    const std::string prefix = name.substr(0, pos);
    if (H5Lexists(id(), prefix.c_str(), H5P_DEFAULT) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
    if (pos == std::string::npos) return true;
  }
}

static bool IsType(const Group& g, const std::string& name, H5O_type_t type) {
  if (!g.Exists(name)) return false;
  Quiet quiet;
  H5O_info_t info;
  if (H5Oget_info_by_name(g.id(), name.c_str(), &info, H5P_DEFAULT) < 0) {
    H5Eclear2(H5E_DEFAULT);
    return false;
  }
  return info.type == type;
}

bool Group::IsGroup(const std::string& name) const { return IsType(*this, name, H5O_TYPE_GROUP); }

bool Group::IsDataset(const std::string& name) const { return IsType(*this, name, H5O_TYPE_DATASET); }

Group Group::OpenGroup(const std::string& name) const {
  if (!IsGroup(name)) Fail(Where(name), "no such group");
  Quiet quiet;
  Id g(H5Gopen2(id(), name.c_str(), H5P_DEFAULT), H5Gclose);
  if (!g.valid()) Fail(Where(name), "cannot open group");
  return Group(file_, JoinPath(path_, name), std::move(g));
}

Group Group::CreateGroup(const std::string& name) {
  Quiet quiet;
  Id lcpl = ParentsCreatingLcpl();
  Id g(H5Gcreate2(id(), name.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (!g.valid()) Fail(Where(name), "cannot create group");
  return Group(file_, JoinPath(path_, name), std::move(g));
}

Group Group::OpenOrCreateGroup(const std::string& name) {
  return Exists(name) ? OpenGroup(name) : CreateGroup(name);
}

std::vector<std::string> Group::ChildNames(H5O_type_t type) const {
  Quiet quiet;
  H5G_info_t info;
  if (H5Gget_info(id(), &info) < 0) Fail(Where(""), "cannot list members");
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t size = H5Lget_name_by_idx(id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0,
                                            H5P_DEFAULT);
    if (size < 0) Fail(Where(""), "cannot read a member name");
    std::string name(static_cast<size_t>(size), '\0');
    H5Lget_name_by_idx(id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(),
                       static_cast<size_t>(size) + 1, H5P_DEFAULT);
    H5O_info_t oinfo;
    if (H5Oget_info_by_name(id(), name.c_str(), &oinfo, H5P_DEFAULT) < 0) {
      H5Eclear2(H5E_DEFAULT);  // e.g. a dangling soft link: not a child of either kind
      continue;
    }
    if (oinfo.type == type) names.push_back(std::move(name));
  }
  return names;
}

std::vector<std::string> Group::GroupNames() const { return ChildNames(H5O_TYPE_GROUP); }

std::vector<std::string> Group::DatasetNames() const { return ChildNames(H5O_TYPE_DATASET); }

void Group::Unlink(const std::string& name) {
  if (!Exists(name)) Fail(Where(name), "cannot remove: no such object");
  Quiet quiet;
  if (H5Ldelete(id(), name.c_str(), H5P_DEFAULT) < 0) Fail(Where(name), "cannot remove");
}

// ---- Group: attributes ----

bool Group::HasAttribute(const std::string& name) const {
  Quiet quiet;
  const htri_t exists = H5Aexists(id(), name.c_str());
  if (exists < 0) Fail(Where(""), "cannot look up attribute '" + name + "'");
  return exists > 0;
}

std::vector<std::string> Group::AttributeNames() const {
  Quiet quiet;
  H5O_info_t info;
  if (H5Oget_info(id(), &info) < 0) Fail(Where(""), "cannot list attributes");
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.num_attrs; ++i) {
    const Id a(H5Aopen_by_idx(id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, H5P_DEFAULT, H5P_DEFAULT),
               H5Aclose);
    if (!a.valid()) Fail(Where(""), "cannot open attribute " + std::to_string(i));
    const ssize_t size = H5Aget_name(a.get(), 0, nullptr);
    std::string name(static_cast<size_t>(std::max<ssize_t>(size, 0)), '\0');
    H5Aget_name(a.get(), name.size() + 1, name.data());
    names.push_back(std::move(name));
  }
  return names;
}

/// The longest fixed-length string attribute read, bytes (a config YAML is a few KiB).
constexpr size_t kMaxFixedStringBytes = 64u << 20;

/// Opens attribute `name` of `g` and its type, or throws naming it.
static std::pair<Id, Id> OpenAttribute(const Group& g, const std::string& name,
                                       const std::string& where) {
  if (!g.HasAttribute(name)) Fail(where, "missing attribute '" + name + "'");
  Id a(H5Aopen(g.id(), name.c_str(), H5P_DEFAULT), H5Aclose);
  if (!a.valid()) Fail(where, "cannot open attribute '" + name + "'");
  Id type(H5Aget_type(a.get()), H5Tclose);
  if (!type.valid()) Fail(where, "cannot read the type of attribute '" + name + "'");
  return {std::move(a), std::move(type)};
}

/// Reads the open attribute `a` (named `name`, at `where`) as `mem_type` into `v`, one
/// value, or throws. An attribute whose dataspace holds any other number of values is
/// refused before libhdf5 reads it: it would write them all into `v`.
static void ReadAttributeValue(hid_t a, hid_t mem_type, void* v, const std::string& name,
                               const std::string& where) {
  const Id space(H5Aget_space(a), H5Sclose);
  if (!space.valid()) Fail(where, "cannot read the dataspace of attribute '" + name + "'");
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n != 1) {
    Fail(where, "attribute '" + name + "' holds " + std::to_string(n) + " values, not one");
  }
  if (H5Aread(a, mem_type, v) < 0) Fail(where, "cannot read attribute '" + name + "'");
}

static bool IsBoolEnum(hid_t type) {
  if (H5Tget_class(type) != H5T_ENUM || H5Tget_nmembers(type) != 2) return false;
  char* a = H5Tget_member_name(type, 0);
  char* b = H5Tget_member_name(type, 1);
  const bool is_bool = a && b && std::strcmp(a, "FALSE") == 0 && std::strcmp(b, "TRUE") == 0;
  H5free_memory(a);
  H5free_memory(b);
  return is_bool;
}

AttributeKind Group::AttributeType(const std::string& name) const {
  Quiet quiet;
  const auto [a, type] = OpenAttribute(*this, name, Where(""));
  switch (H5Tget_class(type.get())) {
    case H5T_STRING: return AttributeKind::kString;
    case H5T_INTEGER:
      return H5Tget_sign(type.get()) == H5T_SGN_NONE ? AttributeKind::kUnsigned : AttributeKind::kInteger;
    case H5T_FLOAT: return AttributeKind::kFloat;
    case H5T_ENUM: return IsBoolEnum(type.get()) ? AttributeKind::kBool : AttributeKind::kOther;
    default: return AttributeKind::kOther;
  }
}

/// Replaces attribute `name` of `g` with a scalar of `file_type` holding `value` (of
/// `mem_type`).
static void WriteScalarAttribute(Group& g, const std::string& name, hid_t file_type, hid_t mem_type,
                                 const void* value, const std::string& where) {
  if (g.HasAttribute(name) && H5Adelete(g.id(), name.c_str()) < 0) {
    Fail(where, "cannot replace attribute '" + name + "'");
  }
  Id space(H5Screate(H5S_SCALAR), H5Sclose);
  Id a(H5Acreate2(g.id(), name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!a.valid() || H5Awrite(a.get(), mem_type, value) < 0) {
    Fail(where, "cannot write attribute '" + name + "'");
  }
}

void Group::SetStringAttribute(const std::string& name, const std::string& value,
                               StringStorage storage) {
  Quiet quiet;
  Id type(H5Tcopy(H5T_C_S1), H5Tclose);
  if (storage == StringStorage::kVariableUtf8) {
    H5Tset_size(type.get(), H5T_VARIABLE);
    H5Tset_cset(type.get(), H5T_CSET_UTF8);
    const char* text = value.c_str();
    WriteScalarAttribute(*this, name, type.get(), type.get(), &text, Where(""));
  } else {
    H5Tset_size(type.get(), value.size() + 1);
    H5Tset_strpad(type.get(), H5T_STR_NULLTERM);
    WriteScalarAttribute(*this, name, type.get(), type.get(), value.c_str(), Where(""));
  }
}

void Group::SetIntAttribute(const std::string& name, int64_t value) {
  Quiet quiet;
  WriteScalarAttribute(*this, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &value, Where(""));
}

void Group::SetUintAttribute(const std::string& name, uint64_t value) {
  Quiet quiet;
  WriteScalarAttribute(*this, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, &value, Where(""));
}

void Group::SetFloatAttribute(const std::string& name, double value) {
  Quiet quiet;
  WriteScalarAttribute(*this, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value, Where(""));
}

void Group::SetBoolAttribute(const std::string& name, bool value) {
  Quiet quiet;
  const Id type = BoolType();
  const int8_t v = value ? 1 : 0;
  WriteScalarAttribute(*this, name, type.get(), type.get(), &v, Where(""));
}

std::string Group::ReadStringAttribute(const std::string& name) const {
  Quiet quiet;
  const auto [a, type] = OpenAttribute(*this, name, Where(""));
  if (H5Tget_class(type.get()) != H5T_STRING) Fail(Where(""), "attribute '" + name + "' is not a string");
  std::string out;
  if (H5Tis_variable_str(type.get()) > 0) {
    Id mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
    char* s = nullptr;
    ReadAttributeValue(a.get(), mem.get(), &s, name, Where(""));
    if (s != nullptr) out = s;
    H5free_memory(s);
  } else {
    const size_t size = H5Tget_size(type.get());
    if (size == 0 || size > kMaxFixedStringBytes) {
      Fail(Where(""), "attribute '" + name + "' is a fixed-length string of " + std::to_string(size) +
                          " bytes (at most " + std::to_string(kMaxFixedStringBytes) + ")");
    }
    std::vector<char> buf(size + 1, '\0');
    ReadAttributeValue(a.get(), type.get(), buf.data(), name, Where(""));
    out.assign(buf.data(), strnlen(buf.data(), size));
  }
  return out;
}

/// Reads attribute `name` of `g` (at `where`) as `mem_type` into a T; its type class must be
/// one of `classes`, else throws "attribute '<name>' is not <kind>".
template <typename T>
static T ReadNumberAttribute(const Group& g, const std::string& name, const std::string& where,
                             std::initializer_list<H5T_class_t> classes, const char* kind,
                             hid_t mem_type) {
  Quiet quiet;
  const auto [a, type] = OpenAttribute(g, name, where);
  const H5T_class_t c = H5Tget_class(type.get());
  if (std::find(classes.begin(), classes.end(), c) == classes.end()) {
    Fail(where, "attribute '" + name + "' is not " + kind);
  }
  T v = 0;
  ReadAttributeValue(a.get(), mem_type, &v, name, where);
  return v;
}

int64_t Group::ReadIntAttribute(const std::string& name) const {
  return ReadNumberAttribute<int64_t>(*this, name, Where(""), {H5T_INTEGER}, "an integer",
                                      H5T_NATIVE_INT64);
}

uint64_t Group::ReadUintAttribute(const std::string& name) const {
  bool is_signed = false;
  {
    Quiet quiet;
    const auto [a, type] = OpenAttribute(*this, name, Where(""));
    is_signed = H5Tget_class(type.get()) == H5T_INTEGER && H5Tget_sign(type.get()) != H5T_SGN_NONE;
  }
  if (is_signed) {
    const int64_t v = ReadIntAttribute(name);
    if (v < 0) Fail(Where(""), "attribute '" + name + "' is negative");
    return static_cast<uint64_t>(v);
  }
  return ReadNumberAttribute<uint64_t>(*this, name, Where(""), {H5T_INTEGER}, "an integer",
                                       H5T_NATIVE_UINT64);
}

double Group::ReadFloatAttribute(const std::string& name) const {
  return ReadNumberAttribute<double>(*this, name, Where(""), {H5T_FLOAT, H5T_INTEGER}, "a number",
                                     H5T_NATIVE_DOUBLE);
}

bool Group::ReadBoolAttribute(const std::string& name) const {
  Quiet quiet;
  const auto [a, type] = OpenAttribute(*this, name, Where(""));
  if (IsBoolEnum(type.get())) {
    const Id mem = BoolType();
    int8_t v = 0;
    ReadAttributeValue(a.get(), mem.get(), &v, name, Where(""));
    return v != 0;
  }
  if (H5Tget_class(type.get()) == H5T_INTEGER) {
    int64_t v = 0;
    ReadAttributeValue(a.get(), H5T_NATIVE_INT64, &v, name, Where(""));
    return v != 0;
  }
  Fail(Where(""), "attribute '" + name + "' is not a boolean");
}

// ---- Group: datasets ----

void Group::WriteNumeric(const std::string& name, const std::vector<hsize_t>& shape, hid_t file_type,
                         hid_t mem_type, const void* data) {
  Quiet quiet;
  Id lcpl = ParentsCreatingLcpl();
  Id space(H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr), H5Sclose);
  Id ds(H5Dcreate2(id(), name.c_str(), file_type, space.get(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT),
        H5Dclose);
  if (!ds.valid()) Fail(Where(name), "cannot create dataset");
  if (Elements(shape) > 0 && H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
    Fail(Where(name), "cannot write dataset");
  }
}

void Group::WriteDataset(const std::string& name, const std::vector<hsize_t>& shape, const double* data) {
  WriteNumeric(name, shape, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, data);
}

void Group::WriteDataset(const std::string& name, const std::vector<hsize_t>& shape, const float* data) {
  WriteNumeric(name, shape, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, data);
}

void Group::WriteDataset(const std::string& name, const std::vector<hsize_t>& shape, const int64_t* data) {
  WriteNumeric(name, shape, H5T_STD_I64LE, H5T_NATIVE_INT64, data);
}

void Group::WriteStrings(const std::string& name, const std::vector<std::string>& values) {
  Quiet quiet;
  size_t width = 1;
  for (const std::string& v : values) width = std::max(width, v.size());
  Id type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), width);
  H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
  std::vector<char> buf(width * values.size(), '\0');
  for (size_t i = 0; i < values.size(); ++i) {
    std::copy(values[i].begin(), values[i].end(), buf.begin() + static_cast<std::ptrdiff_t>(i * width));
  }
  const hsize_t n = values.size();
  Id lcpl = ParentsCreatingLcpl();
  Id space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Id ds(H5Dcreate2(id(), name.c_str(), type.get(), space.get(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT),
        H5Dclose);
  if (!ds.valid()) Fail(Where(name), "cannot create dataset");
  if (n > 0 && H5Dwrite(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0) {
    Fail(Where(name), "cannot write dataset");
  }
}

/// Opens dataset `name` of `g`, or throws naming it.
static Id OpenDataset(const Group& g, const std::string& name, const std::string& where) {
  if (!g.IsDataset(name)) Fail(where, g.Exists(name) ? "is not a dataset" : "no such dataset");
  Id ds(H5Dopen2(g.id(), name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.valid()) Fail(where, "cannot open dataset");
  return ds;
}

namespace {

/// Deflate cannot expand data by more than about 1032:1; a chunked dataset claiming more
/// elements than this times the file's size is damaged.
constexpr hsize_t kMaxInflation = 1100;

/// The size of the file at `path` in bytes, or throws.
hsize_t FileSize(const std::string& path, const std::string& where) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || st.st_size < 0) Fail(where, "cannot stat the file");
  return static_cast<hsize_t>(st.st_size);
}

/// A dataset opened and checked: its dataspace, type and stored bytes agree with each
/// other and with the file, so a read of all of it stays inside what libhdf5 holds.
struct CheckedDataset {
  Id ds;
  Id type;                     ///< the file type as stored
  std::vector<hsize_t> dims;   ///< empty for a scalar or null dataspace
  hsize_t points = 0;          ///< number of elements
  size_t width = 0;            ///< bytes per element in the file
  hsize_t bytes = 0;           ///< points * width
  H5D_layout_t layout = H5D_LAYOUT_ERROR;
  haddr_t offset = HADDR_UNDEF;  ///< contiguous only: where the bytes start in the file
};

std::string Str(hsize_t v) { return std::to_string(static_cast<unsigned long long>(v)); }

/// Checks a chunked dataset: chunk shape against the dataspace, filters, and every chunk's
/// place and size in the file.
void CheckChunks(const CheckedDataset& c, hid_t dcpl, hsize_t file_size, const std::string& where) {
  const int rank = static_cast<int>(c.dims.size());
  if (rank == 0) Fail(where, "is chunked but has no dimensions (corrupt file?)");
  std::vector<hsize_t> chunk(c.dims.size(), 0);
  if (H5Pget_chunk(dcpl, rank, chunk.data()) != rank) {
    Fail(where, "has a chunk shape whose rank differs from the dataset's (corrupt file?)");
  }
  hsize_t chunk_points = 1, expected_chunks = 1;
  for (size_t i = 0; i < chunk.size(); ++i) {
    if (chunk[i] == 0) Fail(where, "has a chunk dimension of 0 (corrupt file?)");
    const hsize_t along = c.dims[i] / chunk[i] + (c.dims[i] % chunk[i] != 0 ? 1 : 0);
    if (__builtin_mul_overflow(chunk_points, chunk[i], &chunk_points) ||
        __builtin_mul_overflow(expected_chunks, along, &expected_chunks)) {
      Fail(where, "has a chunk shape too large to address (corrupt file?)");
    }
  }
  hsize_t chunk_bytes = 0;
  if (__builtin_mul_overflow(chunk_points, static_cast<hsize_t>(c.width), &chunk_bytes) ||
      chunk_bytes > (hsize_t{1} << 32)) {
    Fail(where, "has chunks larger than 4 GiB (corrupt file?)");
  }
  const int nfilters = H5Pget_nfilters(dcpl);
  if (nfilters < 0) Fail(where, "cannot read the filter pipeline");
  for (int i = 0; i < nfilters; ++i) {
    unsigned flags = 0;
    size_t nvalues = 0;
    unsigned filter_config = 0;
    const H5Z_filter_t f =
        H5Pget_filter2(dcpl, static_cast<unsigned>(i), &flags, &nvalues, nullptr, 0, nullptr, &filter_config);
    if (f != H5Z_FILTER_DEFLATE && f != H5Z_FILTER_SHUFFLE && f != H5Z_FILTER_FLETCHER32) {
      Fail(where, "uses filter " + std::to_string(f) +
                      "; only deflate (gzip), shuffle and fletcher32 are read");
    }
  }
  if (c.points == 0) return;
  const Id space(H5Dget_space(c.ds.get()), H5Sclose);
  hsize_t nchunks = 0;
  if (H5Dget_num_chunks(c.ds.get(), space.get(), &nchunks) < 0) Fail(where, "cannot index its chunks");
  if (nchunks != expected_chunks) {
    Fail(where, "stores " + Str(nchunks) + " chunks where its shape needs " + Str(expected_chunks) +
                    " (unwritten or corrupt chunks)");
  }
  std::vector<hsize_t> coords(chunk.size(), 0);
  for (hsize_t i = 0; i < nchunks; ++i) {
    unsigned mask = 0;
    haddr_t addr = HADDR_UNDEF;
    hsize_t size = 0;
    if (H5Dget_chunk_info(c.ds.get(), space.get(), i, coords.data(), &mask, &addr, &size) < 0) {
      Fail(where, "cannot read the index of chunk " + Str(i));
    }
    if (addr == HADDR_UNDEF || size == 0 || addr > file_size || size > file_size - addr) {
      Fail(where, "has chunk " + Str(i) + " outside the file (truncated or corrupt file?)");
    }
    const bool unfiltered = nfilters == 0 || mask == (1u << nfilters) - 1;
    if (unfiltered && size != chunk_bytes) {
      Fail(where, "has unfiltered chunk " + Str(i) + " of " + Str(size) + " bytes, expected " +
                      Str(chunk_bytes) + " (corrupt file?)");
    }
  }
  if (c.bytes / kMaxInflation > file_size) {
    Fail(where, "claims " + Str(c.bytes) + " bytes of data, more than its " + Str(file_size) +
                    "-byte file can hold compressed (corrupt file?)");
  }
}

/// Opens dataset `name` of `g` and checks what libhdf5 would trust when reading all of it:
/// the dataspace (rank, dimensions, maximum dimensions, element count without overflow),
/// the element size, the layout (compact, contiguous or chunked; no external or virtual
/// storage) and that the stored bytes match the elements and lie inside the file.
/// Throws Error at `where` naming what is wrong.
CheckedDataset CheckDataset(const Group& g, const std::string& name, const std::string& where) {
  CheckedDataset c;
  c.ds = OpenDataset(g, name, where);
  c.type = Id(H5Dget_type(c.ds.get()), H5Tclose);
  if (!c.type.valid()) Fail(where, "cannot read the dataset's type");
  c.width = H5Tget_size(c.type.get());
  if (c.width == 0) Fail(where, "has an element size of 0 (corrupt file?)");

  const Id space(H5Dget_space(c.ds.get()), H5Sclose);
  if (!space.valid()) Fail(where, "cannot read the dataset's shape");
  const H5S_class_t space_class = H5Sget_simple_extent_type(space.get());
  std::vector<hsize_t> maxdims;
  if (space_class == H5S_NULL) {
    c.points = 0;
  } else if (space_class == H5S_SCALAR) {
    c.points = 1;
  } else if (space_class == H5S_SIMPLE) {
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 1 || rank > H5S_MAX_RANK) Fail(where, "has an invalid rank (corrupt file?)");
    c.dims.assign(static_cast<size_t>(rank), 0);
    maxdims.assign(static_cast<size_t>(rank), 0);
    if (H5Sget_simple_extent_dims(space.get(), c.dims.data(), maxdims.data()) != rank) {
      Fail(where, "cannot read the dataset's shape");
    }
    c.points = 1;
    for (size_t i = 0; i < c.dims.size(); ++i) {
      if (maxdims[i] != H5S_UNLIMITED && maxdims[i] < c.dims[i]) {
        Fail(where, "has a dimension larger than its maximum (corrupt file?)");
      }
      if (__builtin_mul_overflow(c.points, c.dims[i], &c.points)) {
        Fail(where, "has more elements than can be addressed (corrupt file?)");
      }
    }
  } else {
    Fail(where, "has an invalid dataspace (corrupt file?)");
  }
  if (__builtin_mul_overflow(c.points, static_cast<hsize_t>(c.width), &c.bytes) ||
      c.bytes > static_cast<hsize_t>(PTRDIFF_MAX / 2)) {
    Fail(where, "has more bytes than can be addressed (corrupt file?)");
  }

  const Id dcpl(H5Dget_create_plist(c.ds.get()), H5Pclose);
  if (!dcpl.valid()) Fail(where, "cannot read the dataset's storage properties");
  const int external = H5Pget_external_count(dcpl.get());
  if (external != 0) Fail(where, "keeps its data in external files, which are not read");
  c.layout = H5Pget_layout(dcpl.get());
  const hsize_t file_size = FileSize(g.file_path(), where);
  const bool fixed_extent = maxdims == c.dims;
  switch (c.layout) {
    case H5D_COMPACT: {
      if (!fixed_extent) Fail(where, "is compact but resizable (corrupt file?)");
      if (H5Pget_nfilters(dcpl.get()) != 0) Fail(where, "is compact but filtered (corrupt file?)");
      const hsize_t stored = H5Dget_storage_size(c.ds.get());
      if (stored != c.bytes) {
        Fail(where, "holds " + Str(stored) + " bytes of compact data where its " + Str(c.points) +
                        " elements need " + Str(c.bytes) + " (corrupt file?)");
      }
      break;
    }
    case H5D_CONTIGUOUS: {
      if (!fixed_extent) Fail(where, "is contiguous but resizable (corrupt file?)");
      if (H5Pget_nfilters(dcpl.get()) != 0) Fail(where, "is contiguous but filtered (corrupt file?)");
      if (c.bytes == 0) break;
      c.offset = H5Dget_offset(c.ds.get());
      H5Eclear2(H5E_DEFAULT);
      if (c.offset == HADDR_UNDEF) Fail(where, "has no stored data (never written or corrupt file?)");
      const hsize_t stored = H5Dget_storage_size(c.ds.get());
      if (stored < c.bytes) {
        Fail(where, "stores " + Str(stored) + " bytes where its " + Str(c.points) + " elements need " +
                        Str(c.bytes) + " (corrupt file?)");
      }
      if (c.offset > file_size || c.bytes > file_size - c.offset) {
        Fail(where, "has its data at bytes " + Str(c.offset) + ".." + Str(c.offset + c.bytes) +
                        ", outside the " + Str(file_size) + "-byte file (truncated or corrupt file?)");
      }
      break;
    }
    case H5D_CHUNKED: CheckChunks(c, dcpl.get(), file_size, where); break;
    default: Fail(where, "has a storage layout that is not read (virtual or unknown)");
  }
  return c;
}

/// The predefined standard type equal to numeric file type `type` (IEEE f32/f64 or a 1-,
/// 2-, 4- or 8-byte integer, either byte order; or the h5py boolean enum, returned as
/// `bool_type`), or -1 for anything else.
hid_t KnownNumericType(hid_t type, hid_t bool_type) {
  static const hid_t kTypes[] = {
      H5T_IEEE_F64LE, H5T_IEEE_F64BE, H5T_IEEE_F32LE, H5T_IEEE_F32BE, H5T_STD_I64LE, H5T_STD_I64BE,
      H5T_STD_I32LE,  H5T_STD_I32BE,  H5T_STD_I16LE,  H5T_STD_I16BE,  H5T_STD_I8LE,  H5T_STD_I8BE,
      H5T_STD_U64LE,  H5T_STD_U64BE,  H5T_STD_U32LE,  H5T_STD_U32BE,  H5T_STD_U16LE, H5T_STD_U16BE,
      H5T_STD_U8LE,   H5T_STD_U8BE};
  const H5T_class_t c = H5Tget_class(type);
  if (c == H5T_ENUM) return H5Tequal(type, bool_type) > 0 ? bool_type : -1;
  if (c != H5T_INTEGER && c != H5T_FLOAT) return -1;
  for (hid_t known : kTypes) {
    if (H5Tequal(type, known) > 0) return known;
  }
  return -1;
}

/// Reads the `c.bytes` bytes of contiguous dataset `c` from the file at `path` into `out`
/// (at least that size) with bounds-checked reads, or throws Error at `where`.
void ReadContiguousBytes(const CheckedDataset& c, const std::string& path, unsigned char* out,
                         const std::string& where) {
  SGAD_DEMAND(c.layout == H5D_CONTIGUOUS && c.offset != HADDR_UNDEF);
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) Fail(where, "cannot open the file to read the dataset");
  struct stat st {};
  bool ok = ::fstat(fd, &st) == 0 && st.st_size >= 0 &&
            c.offset <= static_cast<hsize_t>(st.st_size) &&
            c.bytes <= static_cast<hsize_t>(st.st_size) - c.offset;
  for (hsize_t done = 0; ok && done < c.bytes;) {
    const size_t want = static_cast<size_t>(std::min<hsize_t>(c.bytes - done, hsize_t{1} << 30));
    const ssize_t got = ::pread(fd, out + done, want, static_cast<off_t>(c.offset + done));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) ok = false;
    else done += static_cast<hsize_t>(got);
  }
  ::close(fd);
  if (!ok) Fail(where, "cannot read the dataset's bytes (truncated file?)");
}

}  // namespace

std::vector<hsize_t> Group::DatasetShape(const std::string& name) const {
  Quiet quiet;
  return CheckDataset(*this, name, Where(name)).dims;
}

void Group::ReadNumeric(const std::string& name, hid_t mem_type, void* out) const {
  Quiet quiet;
  const CheckedDataset c = CheckDataset(*this, name, Where(name));
  const Id bool_type = BoolType();
  const hid_t known = KnownNumericType(c.type.get(), bool_type.get());
  if (known < 0) {
    const H5T_class_t cls = H5Tget_class(c.type.get());
    Fail(Where(name), cls == H5T_INTEGER || cls == H5T_FLOAT || cls == H5T_ENUM
                          ? "has a numeric type that is not read (not IEEE f32/f64, a standard "
                            "integer or the h5py boolean)"
                          : "is not a numeric dataset");
  }
  if (c.points == 0) return;
  if (c.layout != H5D_CONTIGUOUS) {
    // Compact data lives in the checked object header, chunks were checked one by one.
    if (H5Dread(c.ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0) {
      Fail(Where(name), "cannot read dataset (truncated or corrupt file?)");
    }
    return;
  }
  // Contiguous: the bytes are read here, then converted by libhdf5 from the standard type
  // equal to the file's, exactly as H5Dread converts them.
  const size_t mem_width = H5Tget_size(mem_type);
  SGAD_DEMAND(mem_width > 0);
  std::vector<unsigned char> buf(static_cast<size_t>(c.points) * std::max(c.width, mem_width));
  ReadContiguousBytes(c, file_path(), buf.data(), Where(name));
  if (H5Tconvert(known, mem_type, static_cast<size_t>(c.points), buf.data(), nullptr, H5P_DEFAULT) < 0) {
    Fail(Where(name), "cannot convert the dataset's values");
  }
  std::memcpy(out, buf.data(), static_cast<size_t>(c.points) * mem_width);
}

void Group::ReadDataset(const std::string& name, double* out) const {
  ReadNumeric(name, H5T_NATIVE_DOUBLE, out);
}

void Group::ReadDataset(const std::string& name, float* out) const {
  ReadNumeric(name, H5T_NATIVE_FLOAT, out);
}

void Group::ReadDataset(const std::string& name, int64_t* out) const {
  ReadNumeric(name, H5T_NATIVE_INT64, out);
}

std::vector<std::string> Group::ReadStrings(const std::string& name) const {
  Quiet quiet;
  const CheckedDataset c = CheckDataset(*this, name, Where(name));
  const hid_t type = c.type.get();
  if (H5Tget_class(type) != H5T_STRING) Fail(Where(name), "is not a string dataset");
  if (c.dims.size() != 1) Fail(Where(name), "is not 1-D");
  const hsize_t n = c.dims[0];
  std::vector<std::string> out;
  if (n == 0) return out;
  if (H5Tis_variable_str(type) > 0) {
    Id mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(type));
    const Id space(H5Dget_space(c.ds.get()), H5Sclose);
    std::vector<char*> ptrs(n, nullptr);
    if (H5Dread(c.ds.get(), mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()) < 0) {
      Fail(Where(name), "cannot read dataset");
    }
    for (char* p : ptrs) out.emplace_back(p != nullptr ? p : "");
    H5Dvlen_reclaim(mem.get(), space.get(), H5P_DEFAULT, ptrs.data());
  } else {
    const size_t width = c.width;
    std::vector<char> buf(static_cast<size_t>(c.bytes) + 1, '\0');
    if (c.layout == H5D_CONTIGUOUS) {
      // Fixed-length strings are stored as they are read: no conversion.
      ReadContiguousBytes(c, file_path(), reinterpret_cast<unsigned char*>(buf.data()), Where(name));
    } else if (H5Dread(c.ds.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0) {
      Fail(Where(name), "cannot read dataset");
    }
    for (hsize_t i = 0; i < n; ++i) {
      const char* s = buf.data() + i * width;
      out.emplace_back(s, strnlen(s, width));
    }
  }
  return out;
}

// ---- File ----

File File::Create(const std::string& path) {
  Quiet quiet;
  Id id(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  if (!id.valid()) Fail(path, "cannot create file");
  return File(path, std::move(id));
}

File File::Open(const std::string& path, bool writable) {
  Quiet quiet;
  if (std::FILE* probe = std::fopen(path.c_str(), "rb")) {
    std::fclose(probe);
  } else {
    Fail(path, "cannot open file");
  }
  if (H5Fis_hdf5(path.c_str()) <= 0) Fail(path, "not an HDF5 file");
  Id id(H5Fopen(path.c_str(), writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!id.valid()) Fail(path, "cannot open as HDF5 (truncated?)");
  return File(path, std::move(id));
}

bool File::IsHdf5(const std::string& path) {
  Quiet quiet;
  if (std::FILE* probe = std::fopen(path.c_str(), "rb")) {
    std::fclose(probe);
  } else {
    return false;
  }
  const htri_t is = H5Fis_hdf5(path.c_str());
  H5Eclear2(H5E_DEFAULT);
  return is > 0;
}

File::~File() {
  try {
    Close();
  } catch (const Error&) {
    // Destructors must not throw; callers that care call Close().
  }
}

Group File::Root() const {
  if (!is_open()) throw Error(path_ + ": file is closed");
  Quiet quiet;
  Id g(H5Gopen2(id_.get(), "/", H5P_DEFAULT), H5Gclose);
  if (!g.valid()) Fail(path_, "cannot open the root group");
  return Group(path_, "/", std::move(g));
}

void File::Flush() {
  if (!is_open()) throw Error(path_ + ": file is closed");
  Quiet quiet;
  if (H5Fflush(id_.get(), H5F_SCOPE_GLOBAL) < 0) Fail(path_, "cannot flush");
}

void File::Close() {
  if (!is_open()) return;
  Quiet quiet;
  // The identifier is gone either way; it must not be closed twice.
  const hid_t id = id_.release();
  const herr_t flushed = H5Fflush(id, H5F_SCOPE_GLOBAL);
  const herr_t closed = H5Fclose(id);
  if (flushed < 0 || closed < 0) Fail(path_, "cannot flush and close");
}

}  // namespace sgad::hdf5
