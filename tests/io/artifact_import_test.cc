// `bodyspace artifacts import`: stores written by jobs on other machines merged into one, with
// their lineage, idempotently and crash-safely.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <random>
#include <thread>

#include "io/artifact_store.h"
#include "io/atomic_file.h"
#include "io/error.h"
#include "io/manifest.h"
#include "io/sha256.h"
#include "tests/io/make_artifact.h"
#include "tests/io/test_dir.h"

namespace bodyspace::io {
namespace {
namespace fs = std::filesystem;
using testing::MakeArtifact;
using testing::TestDir;

// Everything a store's registry says, to compare two states.
std::string Snapshot(const ArtifactStore& store) {
  std::string s;
  for (const StoredArtifact& a : store.List()) {
    s += a.id + " " + a.kind + " " + a.registered + " " + a.origin + " [";
    for (const auto& t : a.tags) s += t + ",";
    s += "]";
    for (const auto& f : a.files) s += " " + f.name + "=" + f.sha256;
    for (const auto& in : a.inputs) s += " <" + in.role + "=" + in.sha256;
    s += "\n";
  }
  return s;
}

std::vector<std::string> Ids(const LineageNode& n) {
  std::vector<std::string> ids;
  if (n.artifact) ids.push_back(n.artifact->id);
  for (const auto& c : n.children) {
    for (const auto& id : Ids(c)) ids.push_back(id);
  }
  return ids;
}

// Two jobs, each with its own store: the second job's model is made from the first job's log.
// Merged, the model's lineage reaches the log, and a second import changes nothing.
TEST(ArtifactImport, MergesJobStoresWithTheirLineageIdempotently) {
  TestDir dir;
  const fs::path log = MakeArtifact(dir.path() / "log", "babble", "samples");
  const fs::path model = MakeArtifact(dir.path() / "model", "body-model", "weights", {log});
  const fs::path other = MakeArtifact(dir.path() / "other", "babble", "more samples");
  std::string log_id, model_id;
  {
    ArtifactStore job1(dir.path() / "job1");
    log_id = job1.Register(log);
    job1.Tag(log_id, "tx90l-babble@v1");
    ArtifactStore job2(dir.path() / "job2");
    model_id = job2.Register(model);
    job2.Register(other);
  }
  ArtifactStore merged(dir.path() / "merged");
  const ImportReport first = merged.Import(dir.path() / "job1");
  EXPECT_EQ(first.artifacts, 1);
  EXPECT_EQ(first.imported.size(), 1u);
  EXPECT_EQ(first.objects, 2);  // data.txt and manifest.json
  EXPECT_EQ(first.tags_added, std::vector<std::string>{"tx90l-babble@v1"});
  const ImportReport second = merged.Import(dir.path() / "job2");
  EXPECT_EQ(second.imported.size(), 2u);
  ASSERT_EQ(merged.List().size(), 3u);
  const std::vector<std::string> lineage = Ids(merged.Ancestors(model_id));
  ASSERT_EQ(lineage.size(), 2u);
  EXPECT_EQ(lineage[1], log_id);
  EXPECT_EQ(merged.Get("tx90l-babble@v1").id, log_id);
  // The rows as the job's store had them: where it was registered from, and when.
  ArtifactStore job2(dir.path() / "job2");
  EXPECT_EQ(merged.Get(model_id).origin, job2.Get(model_id).origin);
  EXPECT_EQ(merged.Get(model_id).registered, job2.Get(model_id).registered);
  EXPECT_TRUE(merged.Verify().Ok());

  const std::string before = Snapshot(merged);
  const ImportReport again = merged.Import(dir.path() / "job2");
  EXPECT_TRUE(again.imported.empty());
  EXPECT_EQ(again.objects, 0);
  merged.Import(dir.path() / "job1");
  EXPECT_EQ(Snapshot(merged), before);
  EXPECT_TRUE(merged.Verify().Ok());
  // Checked out from the merged store, the model is the job's.
  EXPECT_EQ(ReadFile(merged.Checkout(model_id) / "data.txt"), "weights");
}

TEST(ArtifactImport, KeepsThisStoresTagWhenTheOtherGivesItAnotherArtifact) {
  TestDir dir;
  ArtifactStore a(dir.path() / "a"), b(dir.path() / "b");
  const std::string in_a = a.Register(MakeArtifact(dir.path() / "x", "babble", "x"));
  const std::string in_b = b.Register(MakeArtifact(dir.path() / "y", "babble", "y"));
  a.Tag(in_a, "latest");
  b.Tag(in_b, "latest");
  const ImportReport r = a.Import(dir.path() / "b");
  EXPECT_EQ(r.tags_kept, std::vector<std::string>{"latest"});
  EXPECT_EQ(a.Get("latest").id, in_a);
  EXPECT_EQ(a.List().size(), 2u);
}

// A corrupted object in the other store stops the import before any row names it.
TEST(ArtifactImport, RefusesACorruptedObjectAndWritesNoRow) {
  TestDir dir;
  std::string id;
  {
    ArtifactStore job(dir.path() / "job");
    id = job.Register(MakeArtifact(dir.path() / "a", "babble", "alpha"));
  }
  // The object of data.txt ("alpha"), altered in place.
  const std::string sha = Sha256OfFile(dir.path() / "a" / "data.txt");
  const fs::path object = dir.path() / "job" / "objects" / sha.substr(0, 2) / sha;
  fs::permissions(object, fs::perms::owner_write, fs::perm_options::add);
  std::ofstream(object) << "alphA";
  ArtifactStore merged(dir.path() / "merged");
  try {
    merged.Import(dir.path() / "job");
    FAIL() << "imported a corrupted object";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("corrupted"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(merged.List().empty());
  EXPECT_TRUE(merged.Verify().Ok());
  EXPECT_THROW(merged.Import(dir.path() / "nothing-here"), Error);
  EXPECT_THROW(merged.Import(dir.path() / "merged"), Error);
}

// An import killed at random moments leaves the store whole (verify passes, every row's files
// are there) and the next import completes it.
TEST(ArtifactImport, AKilledImportLeavesAWholeStoreAndTheNextCompletesIt) {
  TestDir dir;
  constexpr int kArtifacts = 60;
  {
    ArtifactStore job(dir.path() / "job");
    for (int i = 0; i < kArtifacts; ++i) {
      const std::string name = "a" + std::to_string(i);
      job.Register(MakeArtifact(dir.path() / name, "babble",
                                std::string(50000 + i, static_cast<char>('a' + i % 26))));
    }
  }
  const fs::path root = dir.path() / "merged";
  { ArtifactStore init(root); }
  std::mt19937 rng(11);
  for (int round = 0; round < 4; ++round) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ArtifactStore store(root);
      store.Import(dir.path() / "job");
      _exit(0);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(rng() % 30));
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    ArtifactStore store(root);
    EXPECT_TRUE(store.Verify().Ok()) << "round " << round;
    // One transaction: all of the job's artifacts or none.
    const std::size_t n = store.List().size();
    EXPECT_TRUE(n == 0 || n == kArtifacts) << n;
  }
  ArtifactStore store(root);
  store.Import(dir.path() / "job");
  EXPECT_EQ(store.List().size(), static_cast<std::size_t>(kArtifacts));
  EXPECT_TRUE(store.Verify().Ok());
  for (const auto& a : store.List()) EXPECT_NO_THROW(store.Checkout(a.id));
}

}  // namespace
}  // namespace bodyspace::io
