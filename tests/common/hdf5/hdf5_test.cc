#include "common/hdf5/hdf5.h"

#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "tests/support/capture_stderr.h"

namespace sgad::hdf5 {
namespace {

std::string TempPath(const std::string& name) {
  return std::string(SGAD_BINARY_DIR) + "/hdf5_test_" + std::to_string(getpid()) + "_" + name;
}

/// Runs `f` with stderr sent to a scratch file; returns what was written there.
template <typename F>
std::string CaptureStderr(F&& f) {
  return testing::CaptureStderr(TempPath("stderr.txt"), f);
}

TEST_CASE("typed attributes and datasets round-trip", "[hdf5]") {
  const std::string path = TempPath("roundtrip.h5");
  {
    File f = File::Create(path);
    Group root = f.Root();
    Group g = root.CreateGroup("a/b");  // creates a too
    g.SetStringAttribute("name", "x\"y\\z");
    g.SetStringAttribute("fixed", "ascii", StringStorage::kFixedAscii);
    g.SetIntAttribute("count", -3);
    g.SetUintAttribute("seed", 18446744073709551615ULL);
    g.SetFloatAttribute("score", 0.1);
    g.SetBoolAttribute("ok", true);
    g.SetIntAttribute("count", 7);  // replaces
    const std::vector<double> m = {1, 2, 3, 4, 5, 6};
    g.WriteDataset("m", {2, 3}, m.data());
    const std::vector<float> v = {1.5f, -2.5f};
    root.WriteDataset("x/y/v", {2}, v.data());  // parents created
    const std::vector<int64_t> i = {0, 0, 1};
    g.WriteDataset("i", {3}, i.data());
    g.WriteDataset("empty", {0, 4}, static_cast<const double*>(nullptr));
    g.WriteStrings("names", {"demo_0", "demo_10"});
    f.Close();
    CHECK_FALSE(f.is_open());
  }
  REQUIRE(File::IsHdf5(path));
  const File f = File::Open(path);
  const Group root = f.Root();
  CHECK(root.Exists("a/b/m"));
  CHECK_FALSE(root.Exists("a/c/m"));  // a missing parent is not an error
  CHECK(root.IsGroup("a/b"));
  CHECK(root.IsDataset("/a/b/m"));
  CHECK(root.GroupNames() == std::vector<std::string>{"a", "x"});
  const Group g = root.OpenGroup("a/b");
  CHECK(g.path() == "/a/b");
  CHECK(g.DatasetNames() == std::vector<std::string>{"empty", "i", "m", "names"});
  CHECK(g.AttributeNames() == std::vector<std::string>{"count", "fixed", "name", "ok", "score", "seed"});
  CHECK(g.AttributeType("name") == AttributeKind::kString);
  CHECK(g.AttributeType("count") == AttributeKind::kInteger);
  CHECK(g.AttributeType("seed") == AttributeKind::kUnsigned);
  CHECK(g.AttributeType("score") == AttributeKind::kFloat);
  CHECK(g.AttributeType("ok") == AttributeKind::kBool);
  CHECK(g.ReadStringAttribute("name") == "x\"y\\z");
  CHECK(g.ReadStringAttribute("fixed") == "ascii");
  CHECK(g.ReadIntAttribute("count") == 7);
  CHECK(g.ReadUintAttribute("seed") == 18446744073709551615ULL);
  CHECK(g.ReadFloatAttribute("score") == 0.1);
  CHECK(g.ReadFloatAttribute("count") == 7.0);
  CHECK(g.ReadBoolAttribute("ok"));
  CHECK(g.DatasetShape("m") == std::vector<hsize_t>{2, 3});
  std::vector<double> m(6);
  g.ReadDataset("m", m.data());
  CHECK(m == std::vector<double>{1, 2, 3, 4, 5, 6});
  std::vector<int64_t> as_int(6);
  g.ReadDataset("m", as_int.data());  // converted by HDF5
  CHECK(as_int[5] == 6);
  std::vector<float> v(2);
  root.ReadDataset("x/y/v", v.data());
  CHECK(v == std::vector<float>{1.5f, -2.5f});
  CHECK(g.DatasetShape("empty") == std::vector<hsize_t>{0, 4});
  CHECK(g.ReadStrings("names") == std::vector<std::string>{"demo_0", "demo_10"});
  std::remove(path.c_str());
}

TEST_CASE("failures are exceptions naming the file and object, with no HDF5 stack printed",
          "[hdf5]") {
  const std::string path = TempPath("errors.h5");
  {
    File f = File::Create(path);
    Group g = f.Root().CreateGroup("data");
    g.SetStringAttribute("text", "t");
    const std::vector<double> d = {1};
    g.WriteDataset("d", {1}, d.data());
  }
  const std::string printed = CaptureStderr([&] {
    const File f = File::Open(path);
    const Group root = f.Root();
    const Group g = root.OpenGroup("data");
    CHECK_THROWS_WITH(root.OpenGroup("nope"), Catch::Contains(path) && Catch::Contains("/nope") &&
                                                  Catch::Contains("no such group"));
    CHECK_THROWS_WITH(g.ReadIntAttribute("text"),
                      Catch::Contains("/data") && Catch::Contains("'text' is not an integer"));
    CHECK_THROWS_WITH(g.ReadStringAttribute("gone"), Catch::Contains("missing attribute 'gone'"));
    CHECK_THROWS_WITH(g.DatasetShape("missing"), Catch::Contains("/data/missing") &&
                                                     Catch::Contains("no such dataset"));
    CHECK_THROWS_WITH(g.ReadStrings("d"), Catch::Contains("not a string dataset"));
    CHECK_THROWS_AS(File::Open(TempPath("absent.h5")), Error);
    Group writable_view = root.OpenGroup("data");
    // The file is read-only: HDF5 itself refuses, and says why.
    CHECK_THROWS_WITH(writable_view.SetIntAttribute("n", 1),
                      Catch::Contains(path) && Catch::Contains("cannot write attribute 'n'"));
  });
  CHECK(printed.empty());
  const std::string text = TempPath("text.h5");
  std::ofstream(text) << "not hdf5\n";
  CHECK_FALSE(File::IsHdf5(text));
  CHECK_THROWS_WITH(File::Open(text), Catch::Contains("not an HDF5 file"));
  std::remove(text.c_str());
  std::remove(path.c_str());
}

/// Writes `values` as dataset `name` of file type `file_type` with creation properties
/// `dcpl` (H5P_DEFAULT: contiguous).
void WriteTyped(hid_t file, const char* name, hid_t file_type, hid_t dcpl, const std::vector<hsize_t>& dims,
                const std::vector<double>& values) {
  const Id space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  const Id ds(H5Dcreate2(file, name, file_type, space.get(), H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose);
  REQUIRE(ds.valid());
  REQUIRE(H5Dwrite(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0);
}

/// Reads all of dataset `name` with H5Dread into `n` elements of `mem_type`.
std::vector<unsigned char> ReadDirect(hid_t file, const char* name, hid_t mem_type, size_t n) {
  std::vector<unsigned char> out(n * H5Tget_size(mem_type));
  const Id ds(H5Dopen2(file, name, H5P_DEFAULT), H5Dclose);
  REQUIRE(H5Dread(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) >= 0);
  return out;
}

/// The file's bytes.
std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Little-endian bytes of `v`.
std::string Le64(uint64_t v) {
  std::string s(8, '\0');
  for (int i = 0; i < 8; ++i) s[static_cast<size_t>(i)] = static_cast<char>((v >> (8 * i)) & 0xff);
  return s;
}

TEST_CASE("an attribute holding more than one value is refused before libhdf5 reads it", "[hdf5]") {
  // Read as one value, libhdf5 would write every element into it (and a fuzzed file with
  // millions of variable-length strings there kept it busy for minutes).
  const std::string path = TempPath("array_attrs.h5");
  {
    Id f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    const hsize_t three = 3;
    const Id space(H5Screate_simple(1, &three, nullptr), H5Sclose);
    const int64_t ints[3] = {1, 2, 3};
    Id a(H5Acreate2(f.get(), "ints", H5T_STD_I64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    REQUIRE(H5Awrite(a.get(), H5T_NATIVE_INT64, ints) >= 0);
    Id vstr(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(vstr.get(), H5T_VARIABLE);
    const char* texts[3] = {"a", "b", "c"};
    Id b(H5Acreate2(f.get(), "texts", vstr.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    REQUIRE(H5Awrite(b.get(), vstr.get(), texts) >= 0);
    const Id null_space(H5Screate(H5S_NULL), H5Sclose);
    Id c(H5Acreate2(f.get(), "empty", H5T_STD_I64LE, null_space.get(), H5P_DEFAULT, H5P_DEFAULT),
         H5Aclose);
    const hsize_t one = 1;
    const Id one_space(H5Screate_simple(1, &one, nullptr), H5Sclose);
    Id d(H5Acreate2(f.get(), "single", H5T_STD_I64LE, one_space.get(), H5P_DEFAULT, H5P_DEFAULT),
         H5Aclose);
    REQUIRE(H5Awrite(d.get(), H5T_NATIVE_INT64, ints + 1) >= 0);
  }
  const File f = File::Open(path);
  const Group root = f.Root();
  CHECK_THROWS_WITH(root.ReadIntAttribute("ints"), Catch::Contains("attribute 'ints' holds 3 values, not one"));
  CHECK_THROWS_WITH(root.ReadStringAttribute("texts"),
                    Catch::Contains("attribute 'texts' holds 3 values, not one"));
  CHECK_THROWS_WITH(root.ReadIntAttribute("empty"), Catch::Contains("attribute 'empty' holds 0 values"));
  CHECK(root.ReadIntAttribute("single") == 2);  // a one-element array is one value
  std::remove(path.c_str());
}

TEST_CASE("every numeric file type and layout reads exactly as H5Dread reads it", "[hdf5]") {
  const std::string path = TempPath("types.h5");
  const hid_t file_types[] = {H5T_IEEE_F64LE, H5T_IEEE_F64BE, H5T_IEEE_F32LE, H5T_IEEE_F32BE,
                              H5T_STD_I64LE,  H5T_STD_I64BE,  H5T_STD_I32LE,  H5T_STD_I16BE,
                              H5T_STD_I8LE,   H5T_STD_U64LE,  H5T_STD_U32BE,  H5T_STD_U8LE};
  const std::vector<hsize_t> dims = {7, 3};
  std::vector<double> values;
  for (int i = 0; i < 21; ++i) values.push_back(std::ldexp(std::sin(1.0 + i), i % 9) * (i % 2 ? -1 : 1));
  values[4] = 1e300;  // out of range for f32 and every integer: HDF5 clamps or overflows
  values[5] = 3.0;
  Id compact(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_layout(compact.get(), H5D_COMPACT);
  Id chunked(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  const hsize_t chunk[2] = {4, 2};
  H5Pset_chunk(chunked.get(), 2, chunk);
  H5Pset_shuffle(chunked.get());
  H5Pset_deflate(chunked.get(), 6);
  const hid_t layouts[] = {H5P_DEFAULT, compact.get(), chunked.get()};
  {
    Id f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    int n = 0;
    for (hid_t type : file_types) {
      for (hid_t dcpl : layouts) {
        const std::string name = "d" + std::to_string(n++);
        WriteTyped(f.get(), name.c_str(), type, dcpl, dims, values);
      }
    }
    // The h5py boolean, contiguous.
    Id b(H5Tenum_create(H5T_NATIVE_INT8), H5Tclose);
    const int8_t no = 0, yes = 1;
    H5Tenum_insert(b.get(), "FALSE", &no);
    H5Tenum_insert(b.get(), "TRUE", &yes);
    const std::vector<int8_t> flags = {0, 1, 1, 0};
    const hsize_t four = 4;
    const Id space(H5Screate_simple(1, &four, nullptr), H5Sclose);
    const Id ds(H5Dcreate2(f.get(), "bools", b.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                H5Dclose);
    REQUIRE(H5Dwrite(ds.get(), b.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, flags.data()) >= 0);
  }
  const std::string printed = CaptureStderr([&] {
    const File f = File::Open(path);
    const Group root = f.Root();
    const Id raw(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    for (int n = 0; n < 36; ++n) {
      const std::string name = "d" + std::to_string(n);
      INFO(name);
      REQUIRE(root.DatasetShape(name) == dims);
      std::vector<double> d(21);
      std::vector<float> s(21);
      std::vector<int64_t> i(21);
      root.ReadDataset(name, d.data());
      root.ReadDataset(name, s.data());
      root.ReadDataset(name, i.data());
      const auto want_d = ReadDirect(raw.get(), name.c_str(), H5T_NATIVE_DOUBLE, 21);
      const auto want_s = ReadDirect(raw.get(), name.c_str(), H5T_NATIVE_FLOAT, 21);
      const auto want_i = ReadDirect(raw.get(), name.c_str(), H5T_NATIVE_INT64, 21);
      CHECK(std::memcmp(d.data(), want_d.data(), want_d.size()) == 0);
      CHECK(std::memcmp(s.data(), want_s.data(), want_s.size()) == 0);
      CHECK(std::memcmp(i.data(), want_i.data(), want_i.size()) == 0);
    }
    std::vector<double> d0(21);
    root.ReadDataset("d0", d0.data());
    CHECK(d0 == values);  // f64 little-endian: the values themselves
    std::vector<double> bools(4);
    root.ReadDataset("bools", bools.data());
    CHECK(bools == std::vector<double>{0, 1, 1, 0});
  });
  CHECK(printed.empty());
  std::remove(path.c_str());
}

TEST_CASE("damaged or unverifiable dataset layouts are refused before libhdf5 reads them", "[hdf5]") {
  const std::string path = TempPath("damaged.h5");
  const std::string external = TempPath("external.bin");
  const std::vector<double> values = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  {
    Id f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    for (const char* name : {"far", "short", "compact0", "fine"}) {
      WriteTyped(f.get(), name, H5T_IEEE_F64LE, H5P_DEFAULT, {12}, values);
    }
    // Created, never written: no storage.
    const hsize_t twelve = 12;
    const Id space(H5Screate_simple(1, &twelve, nullptr), H5Sclose);
    Id unwritten(H5Dcreate2(f.get(), "unwritten", H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT,
                            H5P_DEFAULT),
                 H5Dclose);
    // Data in another file.
    Id efl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    H5Pset_external(efl.get(), external.c_str(), 0, 12 * 8);
    WriteTyped(f.get(), "external", H5T_IEEE_F64LE, efl.get(), {12}, values);
    // Chunked with its second chunk never written.
    Id chunked(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    const hsize_t six = 6;
    H5Pset_chunk(chunked.get(), 1, &six);
    Id partial(H5Dcreate2(f.get(), "partial", H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, chunked.get(),
                          H5P_DEFAULT),
               H5Dclose);
    const hsize_t start = 0;
    const Id mem(H5Screate_simple(1, &six, nullptr), H5Sclose);
    const Id sel(H5Dget_space(partial.get()), H5Sclose);
    H5Sselect_hyperslab(sel.get(), H5S_SELECT_SET, &start, nullptr, &six, nullptr);
    REQUIRE(H5Dwrite(partial.get(), H5T_NATIVE_DOUBLE, mem.get(), sel.get(), H5P_DEFAULT, values.data()) >= 0);
    // A numeric type outside the standard ones: 80-bit long double.
    Id ld(H5Dcreate2(f.get(), "long_double", H5T_NATIVE_LDOUBLE, space.get(), H5P_DEFAULT, H5P_DEFAULT,
                     H5P_DEFAULT),
          H5Dclose);
    REQUIRE(H5Dwrite(ld.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0);
  }
  // Damage three layout messages the way a flipped byte does: each is version 3, class 1
  // (contiguous), then the data's address and size, 8 bytes each, little-endian.
  std::string bytes = Slurp(path);
  const auto layout_of = [&](const char* name) {
    const Id f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    const Id ds(H5Dopen2(f.get(), name, H5P_DEFAULT), H5Dclose);
    const std::string message = std::string("\x03\x01", 2) + Le64(H5Dget_offset(ds.get())) + Le64(96);
    const size_t at = bytes.find(message);
    REQUIRE(at != std::string::npos);
    REQUIRE(bytes.find(message, at + 1) == std::string::npos);
    return at;
  };
  const size_t far = layout_of("far"), shrt = layout_of("short"), compact0 = layout_of("compact0");
  bytes.replace(far + 2, 8, Le64(bytes.size() - 40));      // runs past the end of the file
  bytes.replace(shrt + 10, 8, Le64(88));                   // one element short
  bytes.replace(compact0 + 1, 3, std::string("\x00\x00\x00", 3));  // compact, 0 bytes
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;

  const std::string printed = CaptureStderr([&] {
    const File f = File::Open(path);
    const Group root = f.Root();
    std::vector<double> out(12);
    CHECK_THROWS_WITH(root.ReadDataset("far", out.data()),
                      Catch::Contains(path) && Catch::Contains("/far") && Catch::Contains("outside the"));
    CHECK_THROWS_WITH(root.DatasetShape("far"), Catch::Contains("outside the"));
    CHECK_THROWS_WITH(root.ReadDataset("short", out.data()),
                      Catch::Contains("/short") && Catch::Contains("stores 88 bytes where its 12 elements need 96"));
    CHECK_THROWS_WITH(root.ReadDataset("compact0", out.data()),
                      Catch::Contains("/compact0") && Catch::Contains("holds 0 bytes of compact data"));
    CHECK_THROWS_WITH(root.ReadDataset("unwritten", out.data()), Catch::Contains("has no stored data"));
    CHECK_THROWS_WITH(root.ReadDataset("external", out.data()), Catch::Contains("external files"));
    CHECK_THROWS_WITH(root.ReadDataset("partial", out.data()),
                      Catch::Contains("stores 1 chunks where its shape needs 2"));
    CHECK_THROWS_WITH(root.ReadDataset("long_double", out.data()),
                      Catch::Contains("numeric type that is not read"));
    root.ReadDataset("fine", out.data());
    CHECK(out == values);
  });
  CHECK(printed.empty());
  std::remove(path.c_str());
  std::remove(external.c_str());
}

}  // namespace
}  // namespace sgad::hdf5
