#pragma once

// A small RAII layer over the HDF5 C API, shared by policy checkpoints and robomimic
// files: owned identifiers, files and groups, typed scalar attributes (string, integer,
// float, boolean) and typed n-D datasets. Every failure throws sgad::hdf5::Error naming
// the file and the object; HDF5's own error stack is never printed.
//
// File types are fixed little-endian IEEE/two's-complement (f64, f32, i64), so files
// written on any machine read the same with h5py. Booleans are the enum h5py uses for
// numpy.bool_ (FALSE = 0, TRUE = 1 over int8).
//
// Thread-safety: none. HDF5 as Debian builds it is not thread-safe; use HDF5 from one
// thread at a time in the whole process.

#include <hdf5.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace sgad::hdf5 {

/// Any HDF5 failure: the message names the file, the object and what failed.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Owns one HDF5 identifier and releases it with its close function. Move-only.
class Id {
 public:
  /// No identifier.
  Id() = default;
  /// Takes `id` (negative: none), released with `close`.
  Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Id() { reset(); }
  Id(Id&& other) noexcept : id_(other.id_), close_(other.close_) { other.id_ = -1; }
  Id& operator=(Id&& other) noexcept;
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;

  /// The raw identifier (negative if none).
  hid_t get() const { return id_; }
  /// True if it holds an identifier.
  bool valid() const { return id_ >= 0; }
  /// Releases the identifier now (errors while closing are ignored).
  void reset();
  /// Gives up ownership without closing; returns the identifier.
  hid_t release() {
    const hid_t id = id_;
    id_ = -1;
    return id;
  }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

/// How a string attribute is stored.
enum class StringStorage {
  kVariableUtf8,  ///< variable-length, UTF-8 (h5py's default for str)
  kFixedAscii,    ///< fixed length (size + 1), null-terminated, ASCII character set
};

/// The type class of an attribute as this layer reads it.
enum class AttributeKind { kString, kInteger, kUnsigned, kFloat, kBool, kOther };

/// A group of an open file (the root group included). Holds its own identifier, so it
/// stays valid while the file is open. Move-only.
class Group {
 public:
  /// The file's path, for messages.
  const std::string& file_path() const { return file_; }
  /// This group's path inside the file, e.g. "/data/demo_0".
  const std::string& path() const { return path_; }
  /// The raw identifier, for operations this layer does not cover.
  hid_t id() const { return id_.get(); }

  // ---- structure ----
  /// True if `name` (a relative or absolute path; every prefix is checked) exists.
  bool Exists(const std::string& name) const;
  /// True if `name` exists and is a group.
  bool IsGroup(const std::string& name) const;
  /// True if `name` exists and is a dataset.
  bool IsDataset(const std::string& name) const;
  /// Opens the group `name`; throws if it is missing.
  Group OpenGroup(const std::string& name) const;
  /// Creates the group `name` (and missing parents); throws if it exists.
  Group CreateGroup(const std::string& name);
  /// Opens `name` if it exists, else creates it.
  Group OpenOrCreateGroup(const std::string& name);
  /// Names of the direct children that are groups, in name order.
  std::vector<std::string> GroupNames() const;
  /// Names of the direct children that are datasets, in name order.
  std::vector<std::string> DatasetNames() const;
  /// Removes the link `name` (a child group or dataset); throws if it is missing.
  void Unlink(const std::string& name);

  // ---- scalar attributes of this group ----
  /// True if the attribute exists.
  bool HasAttribute(const std::string& name) const;
  /// Names of every attribute, in name order.
  std::vector<std::string> AttributeNames() const;
  /// The type class of attribute `name`; throws if it is missing.
  AttributeKind AttributeType(const std::string& name) const;
  /// Writes (replacing any existing one) a string attribute.
  void SetStringAttribute(const std::string& name, const std::string& value,
                          StringStorage storage = StringStorage::kVariableUtf8);
  /// Writes (replacing) a 64-bit integer attribute (file type little-endian i64).
  void SetIntAttribute(const std::string& name, int64_t value);
  /// Writes (replacing) an unsigned 64-bit integer attribute (file type little-endian u64).
  void SetUintAttribute(const std::string& name, uint64_t value);
  /// Writes (replacing) a double attribute (file type little-endian f64).
  void SetFloatAttribute(const std::string& name, double value);
  /// Writes (replacing) a boolean attribute (h5py reads numpy.bool_).
  void SetBoolAttribute(const std::string& name, bool value);
  /// Reads a string attribute (variable or fixed length); throws if missing or not a string.
  std::string ReadStringAttribute(const std::string& name) const;
  /// Reads an integer attribute; throws if missing or not an integer.
  int64_t ReadIntAttribute(const std::string& name) const;
  /// Reads an integer attribute as unsigned; throws if missing, not an integer or negative.
  uint64_t ReadUintAttribute(const std::string& name) const;
  /// Reads a numeric (integer or float) attribute as a double; throws otherwise.
  double ReadFloatAttribute(const std::string& name) const;
  /// Reads a boolean (h5py's enum, or an integer: non-zero is true); throws otherwise.
  bool ReadBoolAttribute(const std::string& name) const;

  // ---- datasets (row-major, C order) ----
  /// Creates dataset `name` (and missing parent groups) of `shape`, file type f64,
  /// from `data` (product of shape values; may be null when that is 0).
  void WriteDataset(const std::string& name, const std::vector<hsize_t>& shape, const double* data);
  /// As above, file type f32.
  void WriteDataset(const std::string& name, const std::vector<hsize_t>& shape, const float* data);
  /// As above, file type i64.
  void WriteDataset(const std::string& name, const std::vector<hsize_t>& shape, const int64_t* data);
  /// Creates a 1-D dataset of fixed-length, null-padded byte strings (numpy dtype 'S<n>',
  /// n the longest string, at least 1), as robomimic's masks are.
  void WriteStrings(const std::string& name, const std::vector<std::string>& values);
  /// The dimensions of dataset `name`; throws if it is missing or not a dataset.
  std::vector<hsize_t> DatasetShape(const std::string& name) const;
  /// Reads all of numeric dataset `name`, converted to double, into `out` (sized by the
  /// caller from DatasetShape()).
  void ReadDataset(const std::string& name, double* out) const;
  /// As above, converted to float.
  void ReadDataset(const std::string& name, float* out) const;
  /// As above, converted to int64.
  void ReadDataset(const std::string& name, int64_t* out) const;
  /// Reads a 1-D dataset of strings (fixed or variable length).
  std::vector<std::string> ReadStrings(const std::string& name) const;

 private:
  friend class File;
  Group(std::string file, std::string path, Id id)
      : file_(std::move(file)), path_(std::move(path)), id_(std::move(id)) {}
  /// "file: object: what" for an error about child `name` (empty: this group).
  std::string Where(const std::string& name) const;
  void ReadNumeric(const std::string& name, hid_t mem_type, void* out) const;
  void WriteNumeric(const std::string& name, const std::vector<hsize_t>& shape, hid_t file_type,
                    hid_t mem_type, const void* data);
  std::vector<std::string> ChildNames(H5O_type_t type) const;

  std::string file_;
  std::string path_;
  Id id_;
};

/// An open HDF5 file. Closing (explicitly or on destruction) flushes it. Move-only.
class File {
 public:
  /// Creates `path`, truncating an existing file. Throws Error naming the path.
  static File Create(const std::string& path);
  /// Opens an existing file read-only (or read-write). Throws Error naming the path when
  /// it is missing, not HDF5, or damaged.
  static File Open(const std::string& path, bool writable = false);
  /// True if `path` is a readable HDF5 file (false for a missing or foreign file).
  static bool IsHdf5(const std::string& path);

  ~File();
  File(File&&) noexcept = default;
  File& operator=(File&&) noexcept = default;
  File(const File&) = delete;
  File& operator=(const File&) = delete;

  /// The path it was opened with.
  const std::string& path() const { return path_; }
  /// True until Close().
  bool is_open() const { return id_.valid(); }
  /// The root group "/".
  Group Root() const;
  /// Writes everything buffered to disk. Throws Error.
  void Flush();
  /// Flushes and closes the file (groups opened from it must be gone); later calls do
  /// nothing. Throws Error.
  void Close();

 private:
  File(std::string path, Id id) : path_(std::move(path)), id_(std::move(id)) {}

  std::string path_;
  Id id_;
};

}  // namespace sgad::hdf5
