#include "io/artifact_store.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <random>
#include <thread>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/manifest.h"
#include "tests/io/make_artifact.h"
#include "tests/io/test_dir.h"

namespace bodyspace::io {
namespace {
namespace fs = std::filesystem;
using testing::MakeArtifact;
using testing::TestDir;

std::string Slurp(const fs::path& p) { return ReadFile(p); }

TEST(ArtifactStore, RegisterIsIdempotentAndFindsByIdPrefixAndTag) {
  TestDir dir;
  ArtifactStore store(dir.path() / "store");
  const fs::path a = MakeArtifact(dir.path() / "a", "babble", "alpha");
  const std::string id = store.Register(a);
  EXPECT_EQ(id.size(), 64u);
  EXPECT_EQ(store.Register(a), id);
  ASSERT_EQ(store.List().size(), 1u);
  EXPECT_EQ(store.Get(id.substr(0, 6)).id, id);
  store.Tag(id.substr(0, 8), "tx90l-babble@v1");
  const StoredArtifact got = store.Get("tx90l-babble@v1");
  EXPECT_EQ(got.id, id);
  EXPECT_EQ(got.kind, "babble");
  EXPECT_EQ(got.metrics["size"], 5);
  ASSERT_EQ(got.tags.size(), 1u);
  // data.txt and the manifest.
  EXPECT_EQ(got.files.size(), 2u);
  EXPECT_TRUE(store.List("body-model").empty());
  EXPECT_THROW(store.Tag(id, "bad tag"), Error);
  EXPECT_THROW(store.Get("nothing-by-this-name"), Error);
}

TEST(ArtifactStore, LineageFollowsTheManifestsInAnyRegistrationOrder) {
  TestDir dir;
  const fs::path log = MakeArtifact(dir.path() / "log", "babble", "samples");
  const fs::path model = MakeArtifact(dir.path() / "model", "body-model", "weights", {log});
  const fs::path plan = MakeArtifact(dir.path() / "plan", "plan", "program", {model, log});
  ArtifactStore store(dir.path() / "store");
  // Children first: the edges come from hashes, not from the order of registration.
  const std::string p = store.Register(plan);
  const std::string m = store.Register(model);
  const std::string l = store.Register(log);
  const LineageNode up = store.Ancestors(p);
  ASSERT_EQ(up.children.size(), 2u);
  EXPECT_EQ(up.children[0].artifact->id, m);
  ASSERT_EQ(up.children[0].children.size(), 1u);
  EXPECT_EQ(up.children[0].children[0].artifact->id, l);
  EXPECT_EQ(up.children[1].artifact->id, l);
  const LineageNode down = store.Descendants(l);
  ASSERT_EQ(down.children.size(), 2u);  // the model and the plan
  // An input that is one file of an artifact (train-space reads BABBLE/tcp.pcd) links too.
  ArtifactWriter w(dir.path() / "map", "space-map", false);
  WriteFileAtomic(w.PathFor("nodes.csv"), "1,2,3\n");
  w.AddInput("cloud", log / "data.txt");
  const std::string map = store.Register(w.Commit());
  const LineageNode map_up = store.Ancestors(map);
  ASSERT_EQ(map_up.children.size(), 1u);
  ASSERT_TRUE(map_up.children[0].artifact.has_value());
  EXPECT_EQ(map_up.children[0].artifact->id, l);
}

TEST(ArtifactStore, VerifyFindsAFlippedByteAndCheckoutRefusesIt) {
  TestDir dir;
  ArtifactStore store(dir.path() / "store");
  const std::string id = store.Register(MakeArtifact(dir.path() / "a", "babble", "abcdefgh"));
  EXPECT_TRUE(store.Verify().Ok());
  const fs::path checkout = store.Checkout(id);
  EXPECT_EQ(Slurp(checkout / "data.txt"), "abcdefgh");
  EXPECT_NO_THROW(ReadAndVerifyArtifact(checkout, "babble"));
  // Flip one byte of the stored object (objects are read-only: make it writable first).
  const StoredArtifact a = store.Get(id);
  fs::path object;
  for (const auto& f : a.files) {
    if (f.name == "data.txt")
      object = dir.path() / "store" / "objects" / f.sha256.substr(0, 2) / f.sha256;
  }
  fs::remove_all(checkout);
  fs::permissions(object, fs::perms::owner_all);
  {
    std::fstream f(object, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(3);
    f.put('X');
  }
  const VerifyReport r = store.Verify();
  ASSERT_EQ(r.problems.size(), 1u);
  EXPECT_EQ(r.problems[0].artifact, id);
  EXPECT_EQ(r.problems[0].file, "data.txt");
  EXPECT_NE(r.problems[0].what.find("corrupted"), std::string::npos);
  try {
    store.Checkout(id);
    FAIL() << "checkout of a corrupted object";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("data.txt is corrupted"), std::string::npos) << e.what();
  }
  fs::remove(object);
  EXPECT_EQ(store.Verify().problems.at(0).what, "missing");
}

TEST(ArtifactStore, GcKeepsTaggedArtifactsAndWhatTheyWereMadeFrom) {
  TestDir dir;
  ArtifactStore store(dir.path() / "store");
  const fs::path log = MakeArtifact(dir.path() / "log", "babble", "samples");
  const std::string l = store.Register(log);
  const std::string m = store.Register(MakeArtifact(dir.path() / "m", "body-model", "w1", {log}));
  const std::string old = store.Register(MakeArtifact(dir.path() / "o", "body-model", "w0", {log}));
  const std::string loose = store.Register(MakeArtifact(dir.path() / "x", "scene", "unrelated"));
  store.Tag(m, "tx90l-body@v2");
  const GcReport dry = store.Gc(true, std::chrono::seconds(0));
  EXPECT_EQ(dry.removed_artifacts.size(), 2u);
  EXPECT_EQ(store.List().size(), 4u);
  const GcReport r = store.Gc(false, std::chrono::seconds(0));
  EXPECT_EQ(r.removed_artifacts.size(), 2u);
  EXPECT_EQ(r.removed_objects, 4);  // a data file and a manifest each
  EXPECT_TRUE(store.Find(m).has_value());
  EXPECT_TRUE(store.Find(l).has_value());
  EXPECT_FALSE(store.Find(old).has_value());
  EXPECT_FALSE(store.Find(loose).has_value());
  EXPECT_TRUE(store.Verify().Ok());
}

TEST(ArtifactStore, ExportIsSelfContainedWithItsLineage) {
  TestDir dir;
  ArtifactStore store(dir.path() / "store");
  const fs::path log = MakeArtifact(dir.path() / "log", "babble", "samples");
  store.Register(log);
  const std::string m = store.Register(MakeArtifact(dir.path() / "m", "body-model", "w", {log}));
  const fs::path out = dir.path() / "export";
  store.Export(m, out);
  EXPECT_NO_THROW(ReadAndVerifyArtifact(out, "body-model"));
  const StoredArtifact l = store.Get(store.List("babble").at(0).id);
  EXPECT_NO_THROW(ReadAndVerifyArtifact(out / "lineage" / ("babble-" + l.ShortId()), "babble"));
  EXPECT_TRUE(fs::exists(out / "lineage.json"));
  EXPECT_THROW(store.Export(m, out), Error);  // never into an existing directory
}

// Registrations from several processes at once: each waits for the registry's write lock.
TEST(ArtifactStore, ConcurrentRegistrationsLoseNothing) {
  TestDir dir;
  const fs::path root = dir.path() / "store";
  { ArtifactStore init(root); }
  constexpr int kPerProcess = 15;
  std::vector<pid_t> children;
  for (int p = 0; p < 2; ++p) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      int code = 0;
      try {
        SetSessionStore(root);
        for (int i = 0; i < kPerProcess; ++i) {
          // The stage path: Commit registers in the session store.
          MakeArtifact(dir.path() / ("p" + std::to_string(p) + "_" + std::to_string(i)), "babble",
                       "process " + std::to_string(p) + " artifact " + std::to_string(i));
        }
      } catch (...) {
        code = 1;
      }
      _exit(code);
    }
    children.push_back(pid);
  }
  for (pid_t pid : children) {
    int status = 0;
    waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  ArtifactStore store(root);
  EXPECT_EQ(store.List().size(), 2u * kPerProcess);
  EXPECT_TRUE(store.Verify().Ok());
}

// A writer killed at random moments: whatever it left, no row names a missing object, and every
// artifact directory that exists is whole.
TEST(ArtifactStore, AKilledWriterLeavesNoDanglingRowAndNoHalfArtifact) {
  TestDir dir;
  const fs::path root = dir.path() / "store";
  { ArtifactStore init(root); }
  std::mt19937 rng(7);
  int round_base = 0;
  for (int round = 0; round < 8; ++round, round_base += 1000) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      SetSessionStore(root);
      for (int i = 0;; ++i) {
        const std::string name = "k" + std::to_string(round_base + i);
        std::string content(20000 + i, static_cast<char>('a' + i % 26));
        MakeArtifact(dir.path() / name, "babble", content);
      }
    }
    // Kill at a random moment after the round's first artifact is whole (on a loaded machine
    // a fixed delay could end every round before anything was written).
    const fs::path first = dir.path() / ("k" + std::to_string(round_base));
    for (int wait = 0; wait < 30000 && !fs::exists(first / "manifest.json"); ++wait) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(rng() % 40));
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
  }
  ArtifactStore store(root);
  EXPECT_TRUE(store.Verify().Ok());
  int whole = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) {
    const std::string name = e.path().filename().string();
    // Not the store, and not the staging directories of killed writers.
    if (name[0] != 'k' || name.find(".partial.") != std::string::npos) continue;
    EXPECT_NO_THROW(ReadAndVerifyArtifact(e.path(), "babble")) << name;
    ++whole;
  }
  EXPECT_GT(whole, 0);
  // Every registered artifact can be checked out; leftovers of killed writers go with gc.
  for (const auto& a : store.List()) EXPECT_NO_THROW(store.Checkout(a.id));
  store.Gc(false, std::chrono::seconds(0));
  EXPECT_TRUE(store.Verify().Ok());
}

TEST(ArtifactStore, StageInputsResolveIdsAndTags) {
  TestDir dir;
  const fs::path root = dir.path() / "store";
  std::string id;
  {
    ArtifactStore store(root);
    id = store.Register(MakeArtifact(dir.path() / "a", "babble", "payload"));
    store.Tag(id, "demo-log");
  }
  SetSessionStore(root);
  const std::string by_tag = ResolveArtifactInput("demo-log/data.txt");
  EXPECT_EQ(Slurp(by_tag), "payload");
  EXPECT_NO_THROW(ReadAndVerifyArtifact(ResolveArtifactInput(id.substr(0, 10)), "babble"));
  // Paths that exist stay themselves; unknown names come back unchanged for the stage to report.
  const std::string existing = (dir.path() / "a").string();
  EXPECT_EQ(ResolveArtifactInput(existing), existing);
  EXPECT_EQ(ResolveArtifactInput("no/such/thing"), "no/such/thing");
  SetSessionStore({});
  EXPECT_EQ(ResolveArtifactInput("demo-log"), "demo-log");
}

TEST(ArtifactStore, BadInputsFailClearly) {
  TestDir dir;
  ArtifactStore store(dir.path() / "store");
  fs::create_directories(dir.path() / "plain");
  try {
    store.Register(dir.path() / "plain");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("plain"), std::string::npos);
  }
  // A registry that is not a database.
  fs::create_directories(dir.path() / "broken");
  WriteFileAtomic(dir.path() / "broken" / "registry.sqlite", std::string(4096, 'x'));
  try {
    ArtifactStore broken(dir.path() / "broken");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("registry.sqlite"), std::string::npos) << e.what();
  }
  EXPECT_THROW(store.Untag("never-made"), Error);
}

}  // namespace
}  // namespace bodyspace::io
