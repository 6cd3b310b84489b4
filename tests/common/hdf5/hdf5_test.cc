#include "common/hdf5/hdf5.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

namespace sgad::hdf5 {
namespace {

std::string TempPath(const std::string& name) {
  return std::string(SGAD_BINARY_DIR) + "/hdf5_test_" + std::to_string(getpid()) + "_" + name;
}

/// Runs `f` with stderr sent to a file; returns what was written there.
template <typename F>
std::string CaptureStderr(F&& f) {
  const std::string file = TempPath("stderr.txt");
  std::fflush(stderr);
  const int saved = dup(2);
  const int fd = open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  dup2(fd, 2);
  close(fd);
  f();
  std::fflush(stderr);
  dup2(saved, 2);
  close(saved);
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  std::remove(file.c_str());
  return text.str();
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

}  // namespace
}  // namespace sgad::hdf5
