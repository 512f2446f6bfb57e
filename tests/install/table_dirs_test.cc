// The folders kplan-server looks in for its default tables
// (server/table_dirs.h): computed from the executable's path, and the first
// one that holds a table, with every folder named when none does.
#include "server/table_dirs.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace kplan::server {
namespace {

using ::testing::HasSubstr;

// The layout of a build in build/bin of the checkout (the usual one).
const TableDirLayout kLayout = {.installed = "../share/kplan/ctm",
                                .checkout = "../../data/ctm"};

std::vector<std::string> Dirs(const std::vector<TableDirCandidate>& c) {
  std::vector<std::string> dirs;
  for (const TableDirCandidate& one : c) dirs.push_back(one.dir.string());
  return dirs;
}

TEST(TableDirCandidatesTest, InstalledTablesFirstThenTheCheckout) {
  const std::vector<TableDirCandidate> c =
      TableDirCandidates("/opt/kplan/bin/kplan-server", kLayout);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].dir, "/opt/kplan/share/kplan/ctm");
  EXPECT_TRUE(c[0].marker.empty());
  EXPECT_EQ(c[1].dir, "/opt/data/ctm");
  EXPECT_EQ(c[1].marker, "/opt/proto/kplan/v1/planner.proto");
}

TEST(TableDirCandidatesTest, ABuildTreeFindsItsCheckout) {
  const std::vector<TableDirCandidate> c =
      TableDirCandidates("/home/me/kplan/build/bin/kplan-server", kLayout);
  EXPECT_THAT(Dirs(c),
              ::testing::ElementsAre("/home/me/kplan/build/share/kplan/ctm",
                                     "/home/me/kplan/data/ctm"));
  EXPECT_EQ(c[1].marker, "/home/me/kplan/proto/kplan/v1/planner.proto");
}

TEST(TableDirCandidatesTest, ABuildOutsideTheCheckoutUsesItsRecordedPath) {
  // cmake -S /src/kplan -B /tmp/b: bin is /tmp/b/bin.
  const TableDirLayout layout = {.installed = "../share/kplan/ctm",
                                 .checkout = "../../../src/kplan/data/ctm"};
  EXPECT_THAT(
      Dirs(TableDirCandidates("/tmp/b/bin/kplan-server", layout)),
      ::testing::ElementsAre("/tmp/b/share/kplan/ctm", "/src/kplan/data/ctm"));
}

TEST(TableDirCandidatesTest, SkipsEmptyAndRepeatedFoldersAndTrailingSlashes) {
  EXPECT_THAT(
      Dirs(TableDirCandidates("/a/bin/kplan-server",
                              {.installed = "", .checkout = "../t/./x/../"})),
      ::testing::ElementsAre("/a/t"));
  EXPECT_THAT(Dirs(TableDirCandidates(
                  "/a/bin/kplan-server",
                  {.installed = "../share", .checkout = "../share/"})),
              ::testing::ElementsAre("/a/share"));
  EXPECT_TRUE(TableDirCandidates("/a/bin/kplan-server", {}).empty());
}

class FirstTableDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ =
        std::filesystem::path(::testing::TempDir()) /
        absl::StrCat(
            "kplan-table-dirs-", ::getpid(), "-",
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(root_);
    std::filesystem::create_directories(root_);
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(root_, ec);
  }
  std::filesystem::path Dir(const std::string& name) {
    std::filesystem::create_directories(root_ / name);
    return root_ / name;
  }
  void Touch(const std::filesystem::path& path) {
    std::filesystem::create_directories(path.parent_path());
    std::ofstream(path) << "x";
  }

  std::filesystem::path root_;
};

TEST_F(FirstTableDirTest, HasTableFileSeesKctmAndTsvFilesOnly) {
  const std::filesystem::path other = Dir("other");
  Touch(other / "README.md");
  Touch(other / "table.kctm.bak");
  std::filesystem::create_directories(other / "folder.kctm");
  EXPECT_FALSE(HasTableFile(other));
  EXPECT_FALSE(HasTableFile(root_ / "missing"));
  Touch(Dir("kctm") / "kplan-b2-d12.kctm");
  EXPECT_TRUE(HasTableFile(root_ / "kctm"));
  Touch(Dir("tsv") / "published.tsv");
  EXPECT_TRUE(HasTableFile(root_ / "tsv"));
}

TEST_F(FirstTableDirTest, TakesTheFirstFolderWithATable) {
  Touch(Dir("second") / "b.kctm");
  Touch(Dir("third") / "c.tsv");
  absl::StatusOr<std::filesystem::path> found = FirstTableDir(
      {{root_ / "missing", ""}, {root_ / "second", ""}, {root_ / "third", ""}});
  ASSERT_TRUE(found.ok()) << found.status();
  EXPECT_EQ(*found, root_ / "second");
}

TEST_F(FirstTableDirTest, AFolderCountsOnlyWithItsMarker) {
  Touch(Dir("checkout/data/ctm") / "a.kctm");
  Touch(Dir("fake/data/ctm") / "a.kctm");
  Touch(root_ / "checkout/proto/kplan/v1/planner.proto");
  const std::vector<TableDirCandidate> candidates = {
      {root_ / "fake/data/ctm", root_ / "fake/proto/kplan/v1/planner.proto"},
      {root_ / "checkout/data/ctm",
       root_ / "checkout/proto/kplan/v1/planner.proto"}};
  absl::StatusOr<std::filesystem::path> found = FirstTableDir(candidates);
  ASSERT_TRUE(found.ok()) << found.status();
  EXPECT_EQ(*found, root_ / "checkout/data/ctm");
}

TEST_F(FirstTableDirTest, NoTableNamesEveryFolderAndWhy) {
  Touch(Dir("readme-only") / "README.md");
  Touch(Dir("unmarked") / "a.kctm");
  absl::StatusOr<std::filesystem::path> found = FirstTableDir(
      {{root_ / "missing", ""},
       {root_ / "readme-only", ""},
       {root_ / "unmarked", root_ / "proto/kplan/v1/planner.proto"}});
  ASSERT_FALSE(found.ok());
  EXPECT_EQ(found.status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(
      found.status().message(),
      absl::StrCat(
          "looked in ", (root_ / "missing").string(), " (no such folder), ",
          (root_ / "readme-only").string(), " (no *.kctm or *.tsv file), ",
          (root_ / "unmarked").string(), " (not in a kplan checkout: no ",
          (root_ / "proto/kplan/v1/planner.proto").string(), ")"));
  EXPECT_THAT(std::string(FirstTableDir({}).status().message()),
              HasSubstr("no folder to look in"));
}

TEST(ExecutablePathTest, IsThisTestBinaryResolved) {
  absl::StatusOr<std::filesystem::path> exe = ExecutablePath();
  ASSERT_TRUE(exe.ok()) << exe.status();
  EXPECT_TRUE(exe->is_absolute());
  EXPECT_EQ(exe->filename(), "table_dirs_test");
  EXPECT_EQ(*exe, std::filesystem::canonical(*exe));
}

}  // namespace
}  // namespace kplan::server
