#include "colonsim/common/fs.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>

#include "colonsim/common/error.h"
#include "error_of.h"

namespace colonsim {
namespace {

namespace fs = std::filesystem;
using colonsim::test::ErrorOf;

class FsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("colonsim_fs_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
            "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add);
    fs::remove_all(dir_);
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  // the names in the test's folder: a failed write must leave no temporary file
  std::vector<std::string> Names() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }
  fs::path dir_;
};

TEST_F(FsTest, WritesAndReadsBackTheBytes) {
  const std::string bytes("a\0b\nc", 5);
  WriteFileAtomic(Path("f.bin"), bytes);
  EXPECT_EQ(ReadFile(Path("f.bin")), bytes);
  WriteFileAtomic(Path("f.bin"), "short");
  EXPECT_EQ(ReadFile(Path("f.bin")), "short");
  WriteFileAtomic(Path("empty"), "");
  EXPECT_EQ(ReadFile(Path("empty")), "");
  EXPECT_EQ(Names(), (std::vector<std::string>{"empty", "f.bin"}));
}

TEST_F(FsTest, AMissingFolderNamesTheFileAndTheReason) {
  const std::string path = Path("no/such/summary.json");
  const std::string what = ErrorOf([&] { WriteFileAtomic(path, "{}"); });
  EXPECT_NE(what.find(path), std::string::npos) << what;
  EXPECT_NE(what.find("No such file or directory"), std::string::npos) << what;
  EXPECT_NE(what.find("hint"), std::string::npos) << what;
}

TEST_F(FsTest, AnUnwritableFolderKeepsTheOldFile) {
  if (::geteuid() == 0) GTEST_SKIP() << "root writes into read-only folders";
  fs::create_directories(dir_ / "ro");
  WriteFileAtomic(Path("ro/f.txt"), "old");
  fs::permissions(dir_ / "ro", fs::perms::owner_read | fs::perms::owner_exec);
  const std::string what = ErrorOf([&] { WriteFileAtomic(Path("ro/f.txt"), "new"); });
  fs::permissions(dir_ / "ro", fs::perms::owner_all);
  EXPECT_NE(what.find(Path("ro/f.txt")), std::string::npos) << what;
  EXPECT_NE(what.find("Permission denied"), std::string::npos) << what;
  EXPECT_EQ(ReadFile(Path("ro/f.txt")), "old");
}

TEST_F(FsTest, AFailedRenameKeepsTheOldFileAndNoTemporary) {
  // a folder where the file goes: the rename over it fails, as root too
  fs::create_directories(dir_ / "target" / "inside");
  const std::string what = ErrorOf([&] { WriteFileAtomic(Path("target"), "new"); });
  EXPECT_NE(what.find(Path("target")), std::string::npos) << what;
  EXPECT_NE(what.find("Is a directory"), std::string::npos) << what;
  EXPECT_TRUE(fs::is_directory(dir_ / "target" / "inside"));
  EXPECT_EQ(Names(), std::vector<std::string>{"target"});
}

TEST_F(FsTest, AFullDiskKeepsTheOldFileAndNoTemporary) {
  WriteFileAtomic(Path("f.txt"), "old");
  // a file size limit fails the write as a full disk does (EFBIG), as root too
  std::signal(SIGXFSZ, SIG_IGN);
  rlimit saved;
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  rlimit small = saved;
  small.rlim_cur = 16;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const std::string what = ErrorOf([&] { WriteFileAtomic(Path("f.txt"), std::string(4096, 'x')); });
  ::setrlimit(RLIMIT_FSIZE, &saved);
  std::signal(SIGXFSZ, SIG_DFL);
  EXPECT_NE(what.find(Path("f.txt")), std::string::npos) << what;
  EXPECT_NE(what.find("File too large"), std::string::npos) << what;
  EXPECT_NE(what.find("disk space"), std::string::npos) << what;
  EXPECT_EQ(ReadFile(Path("f.txt")), "old");
  EXPECT_EQ(Names(), std::vector<std::string>{"f.txt"});
}

TEST_F(FsTest, ReadingAMissingFileOrAFolderNamesIt) {
  const std::string missing = ErrorOf([&] { ReadFile(Path("none.ckpt"), "checkpoint"); });
  EXPECT_NE(missing.find("checkpoint " + Path("none.ckpt")), std::string::npos) << missing;
  EXPECT_NE(missing.find("No such file"), std::string::npos) << missing;
  EXPECT_NE(missing.find("hint"), std::string::npos) << missing;
  const std::string folder = ErrorOf([&] { ReadFile(dir_.string()); });
  EXPECT_NE(folder.find("Is a directory"), std::string::npos) << folder;
}

}  // namespace
}  // namespace colonsim
