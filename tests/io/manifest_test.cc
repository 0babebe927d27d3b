#include "io/manifest.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/sha256.h"
#include "tests/io/test_dir.h"

namespace bodyspace::io {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

TEST(Sha256, KnownVectors) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(AtomicFile, WritesWholeFileAndLeavesNoTemporaries) {
  testing::TestDir dir;
  WriteFileAtomic(dir / "a.txt", std::string("hello"));
  WriteFileAtomic(dir / "a.txt", std::string("world!"));
  EXPECT_EQ(ReadFile(dir / "a.txt"), "world!");
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST(AtomicFile, FailedWriterLeavesNothing) {
  testing::TestDir dir;
  EXPECT_THROW(WriteFileAtomicVia(dir / "b.bin",
                                  [](const fs::path& tmp) {
                                    std::ofstream(tmp) << "partial";
                                    throw Error("writer failed");
                                  }),
               Error);
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(ReadFile, MissingFileNamesIt) {
  try {
    ReadFile("/nonexistent/x.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/x.json"));
  }
}

TEST(ArtifactWriter, CommitWritesManifestWithHashes) {
  testing::TestDir dir;
  const fs::path out = dir.path() / "art";
  {
    ArtifactWriter w(out, "babble", false);
    WriteFileAtomic(w.PathFor("data.csv"), std::string("a,b\n1,2\n"));
    w.manifest().metrics["samples"] = 1;
    EXPECT_FALSE(fs::exists(out));
    w.Commit();
  }
  ASSERT_TRUE(fs::exists(out / "manifest.json"));
  const Manifest m = ReadAndVerifyArtifact(out, "babble");
  ASSERT_EQ(m.files.size(), 1u);
  EXPECT_EQ(m.files[0].name, "data.csv");
  EXPECT_EQ(m.files[0].bytes, 8u);
  EXPECT_EQ(m.files[0].sha256, Sha256Hex("a,b\n1,2\n"));
  EXPECT_EQ(m.metrics["samples"], 1);
  EXPECT_EQ(m.kind, "babble");
  EXPECT_FALSE(m.producer.code_version.empty());
  // Nothing else is left in the parent directory (no staging leftovers).
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) entries += 1 + 0 * e.is_directory();
  EXPECT_EQ(entries, 1);
}

TEST(ArtifactWriter, UncommittedWriterLeavesNothing) {
  testing::TestDir dir;
  {
    ArtifactWriter w(dir.path() / "art", "babble", false);
    WriteFileAtomic(w.PathFor("data.csv"), std::string("x"));
  }
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(ArtifactWriter, RefusesToOverwriteUnlessTold) {
  testing::TestDir dir;
  const fs::path out = dir.path() / "art";
  {
    ArtifactWriter w(out, "babble", false);
    WriteFileAtomic(w.PathFor("v"), std::string("1"));
    w.Commit();
  }
  EXPECT_THROW(ArtifactWriter(out, "babble", false), Error);
  {
    ArtifactWriter w(out, "babble", true);
    WriteFileAtomic(w.PathFor("v"), std::string("2"));
    w.Commit();
  }
  EXPECT_EQ(ReadFile(out / "v"), "2");
}

class CorruptArtifact : public ::testing::Test {
 protected:
  void SetUp() override {
    out_ = dir_.path() / "art";
    ArtifactWriter w(out_, "space-map", false);
    WriteFileAtomic(w.PathFor("nodes.csv"), std::string("0.1,0.2,0.3\n"));
    w.Commit();
  }
  std::string ErrorOf(const std::string& kind = "space-map") {
    try {
      ReadAndVerifyArtifact(out_, kind);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  testing::TestDir dir_;
  fs::path out_;
};

TEST_F(CorruptArtifact, FlippedByteIsFound) {
  std::string s = ReadFile(out_ / "nodes.csv");
  s[2] = '9';
  std::ofstream(out_ / "nodes.csv", std::ios::binary) << s;
  EXPECT_THAT(ErrorOf(), HasSubstr("SHA-256 does not match"));
}

TEST_F(CorruptArtifact, TruncatedFileIsFound) {
  std::ofstream(out_ / "nodes.csv", std::ios::binary) << "0.1";
  EXPECT_THAT(ErrorOf(), HasSubstr("truncated"));
}

TEST_F(CorruptArtifact, MissingFileIsFound) {
  fs::remove(out_ / "nodes.csv");
  EXPECT_THAT(ErrorOf(), HasSubstr("missing"));
}

TEST_F(CorruptArtifact, WrongKindIsRefused) {
  EXPECT_THAT(ErrorOf("body-model"), HasSubstr("expected \"body-model\""));
}

TEST_F(CorruptArtifact, WrongFormatTagIsRefused) {
  std::string m = ReadFile(out_ / "manifest.json");
  m.replace(m.find("bodyspace.manifest/1"), 20, "bodyspace.manifest/9");
  std::ofstream(out_ / "manifest.json") << m;
  EXPECT_THAT(ErrorOf(), HasSubstr("wrong format tag"));
}

TEST_F(CorruptArtifact, TruncatedManifestIsRefused) {
  std::string m = ReadFile(out_ / "manifest.json");
  std::ofstream(out_ / "manifest.json") << m.substr(0, m.size() / 2);
  EXPECT_THAT(ErrorOf(), HasSubstr("invalid JSON"));
}

TEST(ReadAndVerifyArtifact, NotADirectory) {
  EXPECT_THROW(ReadAndVerifyArtifact("/nonexistent/dir", ""), Error);
}

// Found by tests/fuzz/manifest_fuzz (issue 24): a number beyond double's range escaped the JSON
// reader as nlohmann's out_of_range, not an Error.
TEST(ReadAndVerifyArtifact, FuzzFoundNumberOverflow) {
  testing::TestDir dir;
  WriteFileAtomic(
      dir / "manifest.json",
      std::string("{\n"
                  "  \"created\":802000e645771a60984c'6c963f6ee602a6230e45237bdz60e91cc1a\"\n"
                  "    }\013   \"tx90l\",\n"
                  "    \"samples\": 1\n"
                  "  }\n"));
  try {
    ReadAndVerifyArtifact(dir.path(), "");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("manifest.json: invalid JSON (number overflow parsing"));
  }
}

// Found by tests/fuzz/manifest_fuzz: a file entry without "bytes" escaped as nlohmann's
// out_of_range.
TEST(ReadAndVerifyArtifact, FuzzFoundFileWithoutBytes) {
  testing::TestDir dir;
  WriteFileAtomic(dir / "data.csv", std::string("x\n1\n"));
  WriteFileAtomic(dir / "manifest.json", std::string(R"({
  "created": "2026-12-24T13:59:39Z",
  "files": [
    {
      "b.tes": 4,
      "name": "data.csv",
      "sha256": "daff832f820000e645771a60983c76c963f6ee602a6230e45237bd360e91cc1a"
    }
  ],
  "format": "bodyspace.manifest/1",
  "inputs": [],
  "kind": "babble",
  "metrics": {
  },
  "producer": {
    "code_version": "21969d1-d#rty",
    "command_line": "",
    "opvions": {}
  }
})"));
  try {
    ReadAndVerifyArtifact(dir.path(), "");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("manifest.json: files[0].bytes: missing"));
  }
}

}  // namespace
}  // namespace bodyspace::io
