// SPDX-License-Identifier: BSD-3-Clause
#include "store/sqlite_backend.h"

#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <system_error>
#include <thread>

namespace somkb::store::internal {
namespace {

constexpr int kApplicationId = 0x534f4d4b;  // "SOMK"
// Version 2 marks literals typed xsd:string explicitly (kTypedStringKindBit);
// version 1 files read unchanged and are upgraded when opened for writing, so
// an older somkb refuses a file that may hold the bit rather than misread it.
constexpr const char* kSchemaVersion = "2";
constexpr const char* kOldestReadableVersion = "1";

constexpr const char* kSchemaSql = R"sql(
CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT NOT NULL) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS terms(id INTEGER PRIMARY KEY, kind INTEGER NOT NULL,
  value BLOB NOT NULL, datatype INTEGER NOT NULL, lang TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS quads(g INTEGER NOT NULL, s INTEGER NOT NULL, p INTEGER NOT NULL,
  o INTEGER NOT NULL, PRIMARY KEY(g, s, p, o)) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS rules(name TEXT PRIMARY KEY, text TEXT NOT NULL) WITHOUT ROWID;
)sql";

// terms.kind is the TermKind, plus this bit for a literal written
// "x"^^xsd:string. Files written before the bit existed never have it, so they
// read as they always did (every xsd:string plain).
constexpr int kTypedStringKindBit = 8;

// A prepared statement that finalizes itself.
class Stmt {
 public:
  Stmt() = default;
  ~Stmt() { sqlite3_finalize(stmt_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  int Prepare(sqlite3* db, const char* sql) {
    return sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr);
  }
  sqlite3_stmt* get() const { return stmt_; }

 private:
  sqlite3_stmt* stmt_ = nullptr;
};

std::string NowIso() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

Status SqliteBackend::Error(int rc, const std::string& what) const {
  const std::string file = path_.string();
  const char* detail = db_ != nullptr ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
  std::string msg = what + " " + file + ": " + detail;
  switch (rc & 0xff) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return FailedPreconditionError(msg +
                                     "; another process is using the knowledge base: stop it "
                                     "(e.g. 'somkb serve') or wait, then retry");
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
      return CorruptionError(msg +
                             "; the file is not a somkb database or is damaged: restore it "
                             "from a backup or give another --kb file");
    case SQLITE_FULL:
      return ResourceExhaustedError(msg +
                                    "; the disk is full: free space and retry (nothing of "
                                    "this commit was stored)");
    case SQLITE_READONLY:
    case SQLITE_PERM:
    case SQLITE_AUTH:
      return PermissionDeniedError(msg +
                                   "; the file or its directory is not writable: check "
                                   "permissions");
    case SQLITE_CANTOPEN:
      return IOError(msg + "; check that the directory exists and is writable");
    case SQLITE_NOMEM:
      return ResourceExhaustedError(msg + "; out of memory");
    default:
      return IOError(msg + "; check the disk and retry");
  }
}

Status SqliteBackend::Exec(const char* sql) {
  char* err = nullptr;
  int rc = sqlite3_exec(db_, sql, nullptr, nullptr, &err);
  sqlite3_free(err);
  if (rc != SQLITE_OK) return Error(rc, "sqlite error on");
  return Status::Ok();
}

Result<std::unique_ptr<SqliteBackend>> SqliteBackend::Open(const std::filesystem::path& path,
                                                           bool read_only) {
  sqlite3* db = nullptr;
  int flags = read_only ? SQLITE_OPEN_READONLY : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  flags |= SQLITE_OPEN_NOMUTEX;
  int rc = sqlite3_open_v2(path.c_str(), &db, flags, nullptr);
  std::unique_ptr<SqliteBackend> b(new SqliteBackend(db, path));
  if (rc != SQLITE_OK) return b->Error(rc, "cannot open");
  sqlite3_busy_timeout(db, 5000);
  sqlite3_extended_result_codes(db, 1);

  // application_id tells a somkb file from any other SQLite file.
  int app_id = 0, tables = 0;
  {
    Stmt app;
    rc = app.Prepare(db, "PRAGMA application_id");
    if (rc != SQLITE_OK) return b->Error(rc, "cannot read");
    rc = sqlite3_step(app.get());
    if (rc != SQLITE_ROW) return b->Error(rc, "cannot read");
    app_id = sqlite3_column_int(app.get(), 0);
    Stmt count;
    rc = count.Prepare(db, "SELECT count(*) FROM sqlite_schema");
    if (rc != SQLITE_OK || sqlite3_step(count.get()) != SQLITE_ROW)
      return b->Error(rc, "cannot read");
    tables = sqlite3_column_int(count.get(), 0);
  }  // statements finalized: no read transaction stays open
  if (app_id != kApplicationId && (tables != 0 || app_id != 0)) {
    return CorruptionError(path.string() +
                           " is a SQLite database of another program, not a somkb "
                           "knowledge base; give another --kb file");
  }
  if (read_only) {
    if (tables == 0) return NotFoundError(path.string() + " is empty; load data into it first");
    return b;
  }
  SOMKB_RETURN_IF_ERROR(b->Exec("PRAGMA journal_mode=WAL"));
  SOMKB_RETURN_IF_ERROR(b->Exec("PRAGMA synchronous=FULL"));
  // Inserts arrive sorted (appends), so a small page cache is enough.
  SOMKB_RETURN_IF_ERROR(b->Exec("PRAGMA cache_size=-8192"));
  if (app_id != kApplicationId) {
    SOMKB_RETURN_IF_ERROR(b->Exec("BEGIN IMMEDIATE"));
    Status st = b->Exec(kSchemaSql);
    if (st.ok()) st = b->Exec(("PRAGMA application_id=" + std::to_string(kApplicationId)).c_str());
    if (st.ok()) {
      std::string sql = std::string("INSERT OR IGNORE INTO meta VALUES('somkb.schema_version','") +
                        kSchemaVersion + "'),('somkb.created','" + NowIso() +
                        "'),('somkb.commit_seq','0')";
      st = b->Exec(sql.c_str());
    }
    if (st.ok()) st = b->Exec("COMMIT");
    if (!st.ok()) {
      (void)b->Exec("ROLLBACK");
      return st;
    }
  } else {
    std::string sql = std::string("UPDATE meta SET value='") + kSchemaVersion +
                      "' WHERE key='somkb.schema_version' AND value='" + kOldestReadableVersion +
                      "'";
    SOMKB_RETURN_IF_ERROR(b->Exec(sql.c_str()));
  }
  b->StartCheckpointer();
  return b;
}

SqliteBackend::~SqliteBackend() {
  if (checkpointer_.joinable()) {
    {
      std::lock_guard<std::mutex> lock(ckpt_mu_);
      ckpt_stop_ = true;
    }
    ckpt_cv_.notify_one();
    checkpointer_.join();
  }
  sqlite3_close_v2(ckpt_db_);
  sqlite3_close_v2(db_);  // the last connection: checkpoints the rest
}

int SqliteBackend::OnWalCommit(void* self, sqlite3*, const char*, int pages) {
  auto* b = static_cast<SqliteBackend*>(self);
  if (pages >= kCheckpointPages) {
    {
      std::lock_guard<std::mutex> lock(b->ckpt_mu_);
      b->ckpt_wanted_ = true;
    }
    b->ckpt_cv_.notify_one();
  }
  return SQLITE_OK;
}

// The commit path only appends to the WAL (one sync); copying the WAL back
// into the database file (two more syncs and random writes) runs here. A
// PASSIVE checkpoint never blocks the writer; once it has copied everything,
// the writer's next transaction starts the WAL over.
void SqliteBackend::StartCheckpointer() {
  if (sqlite3_open_v2(path_.c_str(), &ckpt_db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX,
                      nullptr) != SQLITE_OK) {
    // No background checkpoints then: SQLite's own, inside commits.
    sqlite3_close_v2(ckpt_db_);
    ckpt_db_ = nullptr;
    return;
  }
  sqlite3_busy_timeout(ckpt_db_, 5000);
  (void)sqlite3_exec(ckpt_db_, "PRAGMA cache_size=-64", nullptr, nullptr, nullptr);
  sqlite3_wal_hook(db_, &SqliteBackend::OnWalCommit, this);  // replaces the autocheckpoint
  checkpointer_ = std::thread([this] {
    std::unique_lock<std::mutex> lock(ckpt_mu_);
    for (;;) {
      ckpt_cv_.wait(lock, [&] { return ckpt_stop_ || ckpt_wanted_; });
      if (ckpt_stop_) return;
      ckpt_wanted_ = false;
      lock.unlock();
      int log = 0, done = 0;
      (void)sqlite3_wal_checkpoint_v2(ckpt_db_, nullptr, SQLITE_CHECKPOINT_PASSIVE, &log, &done);
      checkpoints_.fetch_add(1, std::memory_order_relaxed);
      lock.lock();
    }
  });
}

Status SqliteBackend::ReadQuads(std::vector<std::pair<TermId, std::vector<Key>>>* graphs,
                                TermId* max_seen,
                                std::uint64_t* seq) {
  (void)sqlite3_exec(db_, "BEGIN", nullptr, nullptr, nullptr);
  Stmt meta;
  int rc = meta.Prepare(db_, "SELECT value FROM meta WHERE key='somkb.commit_seq'");
  if (rc != SQLITE_OK) return Error(rc, "cannot read");
  if ((rc = sqlite3_step(meta.get())) != SQLITE_ROW) return Error(rc, "cannot read");
  *seq =
      std::strtoull(reinterpret_cast<const char*>(sqlite3_column_text(meta.get(), 0)), nullptr, 10);
  Stmt quads;
  rc = quads.Prepare(db_, "SELECT g, s, p, o FROM quads ORDER BY g, s, p, o");
  if (rc != SQLITE_OK) return Error(rc, "cannot read");
  TermId cur_g = kAny, top = 0;
  std::vector<Key>* keys = nullptr;
  while ((rc = sqlite3_step(quads.get())) == SQLITE_ROW) {
    sqlite3_stmt* s = quads.get();
    auto g = static_cast<TermId>(sqlite3_column_int64(s, 0));
    Key k{static_cast<TermId>(sqlite3_column_int64(s, 1)),
          static_cast<TermId>(sqlite3_column_int64(s, 2)),
          static_cast<TermId>(sqlite3_column_int64(s, 3))};
    if (g == 0 || k.a == 0 || k.b == 0 || k.c == 0) {
      return CorruptionError(path_.string() +
                             ": a quad refers to term 0; restore the file from a backup");
    }
    top = std::max({top, g, k.a, k.b, k.c});
    if (keys == nullptr || g != cur_g) {
      graphs->emplace_back(g, std::vector<Key>());
      keys = &graphs->back().second;
      cur_g = g;
    }
    keys->push_back(k);
  }
  if (rc != SQLITE_DONE) return Error(rc, "cannot read quads of");
  (void)sqlite3_exec(db_, "COMMIT", nullptr, nullptr, nullptr);
  *max_seen = top;
  return Status::Ok();
}

Status SqliteBackend::Load(Dictionary* dict, LoadedData* out) {
  // Quads are read on a second connection in parallel with the dictionary
  // (two cores: about half the reopen time). Both run in one read
  // transaction each; their commit_seq must agree.
  sqlite3* qdb = nullptr;
  int qrc =
      sqlite3_open_v2(path_.c_str(), &qdb, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX, nullptr);
  std::unique_ptr<SqliteBackend> reader(new SqliteBackend(qdb, path_));
  if (qrc != SQLITE_OK) return reader->Error(qrc, "cannot open");
  sqlite3_busy_timeout(qdb, 5000);
  // One sequential pass needs no page cache. The default 2 MB one would be
  // freed into this thread's malloc arena, whose top malloc_trim() does not
  // return: about 2 bytes per triple of resident memory after a reopen.
  (void)sqlite3_exec(qdb, "PRAGMA cache_size=-64", nullptr, nullptr, nullptr);
  Status quads_status;
  TermId max_seen = 0;
  std::uint64_t quads_seq = 0;
  std::thread quads_thread(
      [&] { quads_status = reader->ReadQuads(&out->graphs, &max_seen, &quads_seq); });
  struct Joiner {
    std::thread* t;
    ~Joiner() {
      if (t->joinable()) t->join();
    }
  } joiner{&quads_thread};
  (void)sqlite3_exec(db_, "BEGIN", nullptr, nullptr, nullptr);
  Stmt meta;
  int rc = meta.Prepare(db_, "SELECT key, value FROM meta");
  if (rc != SQLITE_OK) return Error(rc, "cannot read");
  while ((rc = sqlite3_step(meta.get())) == SQLITE_ROW) {
    out->meta[reinterpret_cast<const char*>(sqlite3_column_text(meta.get(), 0))] =
        reinterpret_cast<const char*>(sqlite3_column_text(meta.get(), 1));
  }
  if (rc != SQLITE_DONE) return Error(rc, "cannot read");
  auto sv = out->meta.find("somkb.schema_version");
  if (sv == out->meta.end() ||
      (sv->second != kSchemaVersion && sv->second != kOldestReadableVersion)) {
    return FailedPreconditionError(path_.string() + " has schema version " +
                                   (sv == out->meta.end() ? std::string("(none)") : sv->second) +
                                   ", this somkb reads versions " + kOldestReadableVersion +
                                   " to " + kSchemaVersion +
                                   "; export it with the somkb that wrote it and load it again");
  }
  out->version = std::strtoull(out->meta["somkb.commit_seq"].c_str(), nullptr, 10);
  out->meta.erase("somkb.schema_version");
  out->meta.erase("somkb.commit_seq");

  Stmt n;
  if ((rc = n.Prepare(db_, "SELECT count(*) FROM terms")) != SQLITE_OK)
    return Error(rc, "cannot read");
  if (sqlite3_step(n.get()) == SQLITE_ROW)
    dict->Reserve(static_cast<std::size_t>(sqlite3_column_int64(n.get(), 0)));

  Stmt terms;
  rc = terms.Prepare(db_, "SELECT id, kind, value, datatype, lang FROM terms ORDER BY id");
  if (rc != SQLITE_OK) return Error(rc, "cannot read");
  while ((rc = sqlite3_step(terms.get())) == SQLITE_ROW) {
    sqlite3_stmt* s = terms.get();
    auto id = static_cast<TermId>(sqlite3_column_int64(s, 0));
    const int kind_code = sqlite3_column_int(s, 1);
    auto kind = static_cast<TermKind>(kind_code & ~kTypedStringKindBit);
    const bool typed_string = (kind_code & kTypedStringKindBit) != 0;
    const void* v = sqlite3_column_blob(s, 2);
    int vlen = sqlite3_column_bytes(s, 2);
    auto dt = static_cast<TermId>(sqlite3_column_int64(s, 3));
    const unsigned char* lang = sqlite3_column_text(s, 4);
    int llen = sqlite3_column_bytes(s, 4);
    std::string_view value(v ? static_cast<const char*>(v) : "", static_cast<std::size_t>(vlen));
    std::string_view language(lang ? reinterpret_cast<const char*>(lang) : "",
                              static_cast<std::size_t>(llen));
    if (!dict->AppendLoaded(id, kind, value, dt, language, typed_string)) {
      return CorruptionError(path_.string() + ": term " + std::to_string(id) +
                             " is damaged; restore the file from a backup");
    }
  }
  if (rc != SQLITE_DONE) return Error(rc, "cannot read terms of");

  quads_thread.join();
  SOMKB_RETURN_IF_ERROR(quads_status);
  if (quads_seq != out->version) {
    return FailedPreconditionError(path_.string() +
                                   " was written by another process while it was "
                                   "being opened; retry when that writer is done");
  }
  if (max_seen > dict->size()) {
    return CorruptionError(path_.string() +
                           ": a quad refers to a missing term; restore the "
                           "file from a backup");
  }

  Stmt rules;
  if ((rc = rules.Prepare(db_, "SELECT name, text FROM rules")) != SQLITE_OK)
    return Error(rc, "cannot read");
  while ((rc = sqlite3_step(rules.get())) == SQLITE_ROW) {
    const auto* name = reinterpret_cast<const char*>(sqlite3_column_text(rules.get(), 0));
    const auto* text = static_cast<const char*>(sqlite3_column_blob(rules.get(), 1));
    int len = sqlite3_column_bytes(rules.get(), 1);
    out->rules[name] = std::string(text ? text : "", static_cast<std::size_t>(len));
  }
  if (rc != SQLITE_DONE) return Error(rc, "cannot read rules of");
  (void)sqlite3_exec(db_, "COMMIT", nullptr, nullptr, nullptr);
  sqlite3_db_release_memory(db_);  // everything now lives in the in-memory indexes
  return Status::Ok();
}

Status SqliteBackend::Commit(const CommitData& data) {
  return Commit(std::vector<CommitData>{data});
}

Status SqliteBackend::Commit(const std::vector<CommitData>& group) {
  if (group.empty()) return Status::Ok();
  int rc = sqlite3_exec(db_, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK) return Error(rc, "cannot write");
  Status st;
  for (const CommitData& data : group) {
    st = CommitLocked(data);
    if (!st.ok()) break;
  }
  if (st.ok()) {
    rc = sqlite3_exec(db_, "COMMIT", nullptr, nullptr, nullptr);
    if (rc == SQLITE_OK) return Status::Ok();
    st = Error(rc, "cannot commit to");
  }
  sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  return st;
}

Status SqliteBackend::CommitLocked(const CommitData& data) {
  int rc;
  {
    Stmt seq;
    if ((rc = seq.Prepare(db_, "SELECT value FROM meta WHERE key='somkb.commit_seq'")) != SQLITE_OK)
      return Error(rc, "cannot read");
    rc = sqlite3_step(seq.get());
    if (rc != SQLITE_ROW) return Error(rc, "cannot read");
    auto on_disk = std::strtoull(reinterpret_cast<const char*>(sqlite3_column_text(seq.get(), 0)),
                                 nullptr, 10);
    if (on_disk != data.expected_version) {
      return FailedPreconditionError(
          path_.string() +
          " was changed by another process since it was opened; close the other "
          "writer and reopen the knowledge base");
    }
  }
  if (data.last_term >= data.first_new_term) {
    Stmt ins;
    if ((rc = ins.Prepare(db_, "INSERT INTO terms VALUES(?,?,?,?,?)")) != SQLITE_OK)
      return Error(rc, "cannot write");
    sqlite3_stmt* s = ins.get();
    for (TermId id = data.first_new_term; id <= data.last_term; ++id) {
      TermView t = data.dict->Get(id);
      sqlite3_bind_int64(s, 1, id);
      sqlite3_bind_int(s, 2, static_cast<int>(t.kind) | (t.typed_string ? kTypedStringKindBit : 0));
      // Never bind a null pointer: SQLite would store NULL instead of "".
      sqlite3_bind_blob(s, 3, t.value.empty() ? "" : t.value.data(),
                        static_cast<int>(t.value.size()), SQLITE_STATIC);
      sqlite3_bind_int64(s, 4, data.dict->DatatypeId(id));
      sqlite3_bind_text(s, 5, t.language.empty() ? "" : t.language.data(),
                        static_cast<int>(t.language.size()), SQLITE_STATIC);
      if ((rc = sqlite3_step(s)) != SQLITE_DONE) return Error(rc, "cannot write terms to");
      sqlite3_reset(s);
    }
  }
  // Removals first, then additions: one statement each, quads bound in (g, s, p, o) order.
  const std::pair<const std::vector<Quad>*, const char*> quad_ops[] = {
      {data.dels, "DELETE FROM quads WHERE g=? AND s=? AND p=? AND o=?"},
      {data.adds, "INSERT OR IGNORE INTO quads VALUES(?,?,?,?)"}};
  for (const auto& [quads, sql] : quad_ops) {
    if (quads->empty()) continue;
    Stmt stmt;
    if ((rc = stmt.Prepare(db_, sql)) != SQLITE_OK) return Error(rc, "cannot write");
    sqlite3_stmt* s = stmt.get();
    for (const Quad& q : *quads) {
      sqlite3_bind_int64(s, 1, q.g);
      sqlite3_bind_int64(s, 2, q.s);
      sqlite3_bind_int64(s, 3, q.p);
      sqlite3_bind_int64(s, 4, q.o);
      if ((rc = sqlite3_step(s)) != SQLITE_DONE) return Error(rc, "cannot write to");
      sqlite3_reset(s);
    }
  }
  if (!data.rules->empty()) {
    Stmt put, del;
    if ((rc = put.Prepare(db_, "INSERT OR REPLACE INTO rules VALUES(?,?)")) != SQLITE_OK ||
        (rc = del.Prepare(db_, "DELETE FROM rules WHERE name=?")) != SQLITE_OK)
      return Error(rc, "cannot write");
    for (const auto& r : *data.rules) {
      sqlite3_stmt* s = r.put ? put.get() : del.get();
      sqlite3_bind_text(s, 1, r.name.data(), static_cast<int>(r.name.size()), SQLITE_STATIC);
      if (r.put)
        sqlite3_bind_blob(s, 2, r.text.c_str(), static_cast<int>(r.text.size()), SQLITE_STATIC);
      if ((rc = sqlite3_step(s)) != SQLITE_DONE) return Error(rc, "cannot write rules to");
      sqlite3_reset(s);
    }
  }
  Stmt meta;
  if ((rc = meta.Prepare(db_, "INSERT OR REPLACE INTO meta VALUES(?,?)")) != SQLITE_OK)
    return Error(rc, "cannot write");
  auto put_meta = [&](const std::string& k, const std::string& v) {
    sqlite3_bind_text(meta.get(), 1, k.data(), static_cast<int>(k.size()), SQLITE_STATIC);
    sqlite3_bind_text(meta.get(), 2, v.data(), static_cast<int>(v.size()), SQLITE_STATIC);
    int r = sqlite3_step(meta.get());
    sqlite3_reset(meta.get());
    return r;
  };
  for (const auto& [k, v] : *data.meta) {
    if ((rc = put_meta(k, v)) != SQLITE_DONE) return Error(rc, "cannot write to");
  }
  if ((rc = put_meta("somkb.commit_seq", std::to_string(data.new_version))) != SQLITE_DONE)
    return Error(rc, "cannot write to");
  return Status::Ok();
}

std::uint64_t SqliteBackend::FileBytes() const {
  std::error_code ec;
  std::uint64_t n = 0;
  auto a = std::filesystem::file_size(path_, ec);
  if (!ec) n += a;
  auto b = std::filesystem::file_size(path_.string() + "-wal", ec);
  if (!ec) n += b;
  return n;
}

}  // namespace somkb::store::internal
