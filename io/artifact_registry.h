#pragma once

// The artifact store's SQLite registry as its own files see it (artifact_store.cc,
// artifact_import.cc): prepared statements, the connection, write
// transactions. Not an interface of the library.

#include <sqlite3.h>

#include <cstdint>
#include <filesystem>
#include <string>

#include "io/artifact_store.h"
#include "io/error.h"

namespace bodyspace::io::registry {

// A prepared statement; columns and binds are 1-based / 0-based as in SQLite.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql, const std::filesystem::path& where)
      : db_(db), where_(where) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) {
      throw Error(where.string() + ": registry: " + sqlite3_errmsg(db));
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& Bind(int i, const std::string& v) {
    sqlite3_bind_text(stmt_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Statement& Bind(int i, std::int64_t v) {
    sqlite3_bind_int64(stmt_, i, v);
    return *this;
  }
  // True while there is a row.
  bool Step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw Error(where_.string() + ": registry: " + sqlite3_errmsg(db_));
  }
  void Run() {
    while (Step()) {
    }
  }
  std::string Text(int col) const {
    const unsigned char* t = sqlite3_column_text(stmt_, col);
    return t ? reinterpret_cast<const char*>(t) : "";
  }
  std::int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  std::filesystem::path where_;
};

// Every write runs in one; BEGIN IMMEDIATE takes the write lock up front, so two writers wait
// for each other (busy timeout) instead of failing on a lock upgrade.
class Transaction {
 public:
  Transaction(sqlite3* db, const std::filesystem::path& where) : db_(db) {
    char* message = nullptr;
    if (sqlite3_exec(db_, "BEGIN IMMEDIATE", nullptr, nullptr, &message) != SQLITE_OK) {
      const std::string m = message ? message : "unknown error";
      sqlite3_free(message);
      throw Error(where.string() + ": registry: " + m);
    }
  }
  ~Transaction() {
    if (!done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void Commit(const std::filesystem::path& where) {
    char* message = nullptr;
    if (sqlite3_exec(db_, "COMMIT", nullptr, nullptr, &message) != SQLITE_OK) {
      const std::string m = message ? message : "unknown error";
      sqlite3_free(message);
      throw Error(where.string() + ": registry: " + m);
    }
    done_ = true;
  }

 private:
  sqlite3* db_;
  bool done_ = false;
};

}  // namespace bodyspace::io::registry

namespace bodyspace::io {

struct ArtifactStore::Db {
  sqlite3* handle = nullptr;
  std::filesystem::path path;

  ~Db() {
    if (handle) sqlite3_close(handle);
  }
  void Exec(const std::string& sql) const {
    char* message = nullptr;
    if (sqlite3_exec(handle, sql.c_str(), nullptr, nullptr, &message) != SQLITE_OK) {
      const std::string m = message ? message : "unknown error";
      sqlite3_free(message);
      throw Error(path.string() + ": registry: " + m);
    }
  }
  registry::Statement Prepare(const std::string& sql) const {
    return registry::Statement(handle, sql, path);
  }
};

}  // namespace bodyspace::io
