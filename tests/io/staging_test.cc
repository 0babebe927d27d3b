#include "io/staging.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <string>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/manifest.h"
#include "tests/io/test_dir.h"

namespace bodyspace::io {
namespace {

namespace fs = std::filesystem;
using bodyspace::testing::TestDir;

// Runs `body` in a child process that then dies without unwinding (as a kill -9 would leave
// things): what it staged is a dead writer's.
void InDeadChild(const std::function<void()>& body) {
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    body();
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
}

std::set<std::string> Names(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.insert(e.path().filename().string());
  return out;
}

TEST(Staging, SiblingsAreUniqueAndKeepTheirKind) {
  TestDir dir;
  const fs::path art = dir.path() / "art";
  const fs::path a = StagingSibling(art, "partial"), b = StagingSibling(art, "partial");
  EXPECT_NE(a, b);
  EXPECT_EQ(a.parent_path(), dir.path());
  EXPECT_EQ(a.filename().string().rfind("art.partial.", 0), 0u) << a;
  EXPECT_EQ(TemporarySibling(art).filename().string().rfind("art.tmp.", 0), 0u);
}

TEST(Staging, RemovesWhatADeadWriterLeftAndNothingElse) {
  TestDir dir;
  const fs::path art = dir.path() / "art";
  fs::path dead_dir, dead_file;
  InDeadChild([&] {
    fs::create_directories(StagingSibling(art, "partial") / "sub");
    WriteFileAtomic(StagingSibling(art, "partial") / "x.txt", "x");
    std::ofstream(StagingSibling(art, "tmp")) << "half";
  });
  const fs::path live = StagingSibling(art, "partial");  // this process: alive
  fs::create_directories(live);
  // Names this rule cannot judge: an older version's, another host's, another final name's.
  for (const char* other : {"art.partial.12345.678", "art.partial.otherhost_1-999999-0",
                            "artwork.partial.x", "art.json"}) {
    fs::create_directories(dir.path() / other);
  }
  EXPECT_EQ(Names(dir.path()).size(), 8u);
  EXPECT_EQ(RemoveStaleStaging(art), 3);
  EXPECT_EQ(
      Names(dir.path()),
      (std::set<std::string>{live.filename().string(), "art.partial.12345.678",
                             "art.partial.otherhost_1-999999-0", "artwork.partial.x", "art.json"}));
  EXPECT_EQ(RemoveStaleStaging(art), 0);
}

TEST(Staging, LeavesALiveWritersStagingAlone) {
  TestDir dir;
  const fs::path art = dir.path() / "art";
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    fs::create_directories(StagingSibling(art, "partial"));
    char c = 1;
    (void)!::write(ready[1], &c, 1);
    ::pause();
    ::_exit(0);
  }
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  EXPECT_EQ(RemoveStaleStaging(art), 0);
  EXPECT_EQ(Names(dir.path()).size(), 1u);
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  EXPECT_EQ(RemoveStaleStaging(art), 1);
  EXPECT_TRUE(Names(dir.path()).empty());
  ::close(ready[0]);
  ::close(ready[1]);
}

TEST(Staging, PutsBackAnArtifactAKilledReplacementHadMovedAside) {
  TestDir dir;
  const fs::path art = dir.path() / "art";
  // A writer without RENAME_EXCHANGE, killed between its renames: the old artifact aside,
  // the new one staged, nothing at the final name.
  InDeadChild([&] {
    const fs::path staged = StagingSibling(art, "partial");
    fs::path old = staged;
    old += ".old";
    fs::create_directories(old);
    WriteFileAtomic(old / "manifest.json", "{\"old\": true}");
    fs::create_directories(staged);
    WriteFileAtomic(staged / "manifest.json", "{\"new\": true}");
  });
  EXPECT_EQ(RemoveStaleStaging(art), 2);
  EXPECT_EQ(ReadFile(art / "manifest.json"), "{\"old\": true}");
  EXPECT_EQ(Names(dir.path()), (std::set<std::string>{"art"}));

  // When the final name holds something, what was moved aside is only removed.
  InDeadChild([&] {
    fs::path old = StagingSibling(art, "partial");
    old += ".old";
    fs::create_directories(old);
  });
  EXPECT_EQ(RemoveStaleStaging(art), 1);
  EXPECT_EQ(ReadFile(art / "manifest.json"), "{\"old\": true}");
}

TEST(Staging, ReplacesDirectoriesAndFiles) {
  TestDir dir;
  const fs::path art = dir.path() / "art";
  fs::create_directories(art);
  WriteFileAtomic(art / "a", "old");
  fs::path staged = StagingSibling(art, "partial");
  fs::create_directories(staged);
  WriteFileAtomic(staged / "b", "new");
  ReplaceAtomically(staged, art);
  EXPECT_EQ(Names(art), (std::set<std::string>{"b"}));
  EXPECT_EQ(Names(dir.path()), (std::set<std::string>{"art"}));

  const fs::path file = dir.path() / "f.json";
  WriteFileAtomic(file, "1");
  staged = StagingSibling(file, "tmp");
  WriteFileAtomic(staged, "2");
  ReplaceAtomically(staged, file);
  EXPECT_EQ(ReadFile(file), "2");

  staged = StagingSibling(dir.path() / "fresh", "tmp");
  WriteFileAtomic(staged, "3");
  ReplaceAtomically(staged, dir.path() / "fresh");
  EXPECT_EQ(ReadFile(dir.path() / "fresh"), "3");
  EXPECT_THROW(ReplaceAtomically(dir.path() / "missing", dir.path() / "fresh"), Error);

  // The way without an exchange of names gets to the same place.
  staged = StagingSibling(art, "partial");
  fs::create_directories(staged);
  WriteFileAtomic(staged / "c", "newer");
  ReplaceByMovingAside(staged, art);
  EXPECT_EQ(Names(art), (std::set<std::string>{"c"}));
  EXPECT_EQ(Names(dir.path()), (std::set<std::string>{"art", "f.json", "fresh"}));
  EXPECT_THROW(ReplaceByMovingAside(dir.path() / "missing", art), Error);
  EXPECT_EQ(Names(art), (std::set<std::string>{"c"}));  // put back when the new one is missing
}

TEST(Staging, TheNextArtifactWriterClearsAKilledOnesStaging) {
  TestDir dir;
  const fs::path art = dir.path() / "art";
  InDeadChild([&] {
    ArtifactWriter w(art, "babble", false);
    WriteFileAtomic(w.PathFor("log.csv"), "half");
    ::_exit(0);  // no destructor: the staging directory stays, as after kill -9
  });
  ASSERT_EQ(Names(dir.path()).size(), 1u);
  ArtifactWriter w(art, "babble", false);
  WriteFileAtomic(w.PathFor("log.csv"), "whole");
  w.Commit();
  EXPECT_EQ(Names(dir.path()), (std::set<std::string>{"art"}));
  EXPECT_EQ(ReadFile(art / "log.csv"), "whole");
}

}  // namespace
}  // namespace bodyspace::io
