// SPDX-License-Identifier: BSD-3-Clause
//
// The socket server. Invariants:
//  - Only the I/O thread reads from a connection, accepts, and closes fds;
//    workers and the writer append replies (and may write them at once)
//    under the connection's mutex, so an fd is never used after close.
//  - A connection has at most one request in progress (`busy`): its requests
//    are answered in order. The job that owns it is in exactly one place: the
//    worker queue, a worker, the writer queue, the writer, or parked.
//  - A parked ask keeps its cursor in the connection and is resubmitted by the
//    I/O thread once the client has read enough of the output.
//  - Writes never wait behind asks: a connection whose next request is a
//    write (a small line naming a write op) goes straight to the writer
//    queue, from the I/O thread or from the writer after the write before it,
//    never through the ask queue (ask workers may also run at a lower CPU
//    priority: ServerOptions::ask_nice), and asks run on snapshots, so a
//    saturating load of asks does not delay them. Several writers run writes of
//    different connections at once, so that the backend's group commit can
//    make them durable with one sync.
//  - Quick asks never queue behind slow ones: an ask whose query text took
//    more than ServerOptions::slow_ask_ms of CPU the last time holds one of
//    the few slow slots while it runs (all workers but one by default); when
//    none is free its connection waits in the slow queue, with its decoded
//    ask, and workers go on with the ask queue.
#include "somkb/server/server.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace somkb::server {

Result<WriteResult> Backend::Import(const ImportRequest&) {
  return Status(StatusCode::kUnimplemented,
                "this server cannot import captures (built without the mapping pipeline); run "
                "'somkb --kb DB import CAPTURE' where the KB is not served, or a server built "
                "with -DSOMKB_WITH_MAPPING=ON");
}

Result<bool> AskCursor::NextJson(std::string* out) {
  Bindings bindings;
  SOMKB_ASSIGN_OR_RETURN(bool more, Next(&bindings));
  if (more) AppendBindings(bindings, out);
  return more;
}

namespace {

using Clock = std::chrono::steady_clock;

std::string Errno(const char* what) { return std::string(what) + ": " + std::strerror(errno); }

// CPU time of the calling thread: an ask's cost without the time it waited
// for a core, so that a loaded machine does not make quick asks look slow.
double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

std::string ParentDir(const std::string& path) {
  auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

}  // namespace

std::string ServerOptions::Validate() const {
  if (socket_path.empty()) return "no socket path: pass --socket PATH";
  if (socket_path.size() >= sizeof(sockaddr_un::sun_path))
    return "socket path '" + socket_path + "' is longer than " +
           std::to_string(sizeof(sockaddr_un::sun_path) - 1) + " bytes: choose a shorter path";
  if (max_line_bytes < 1024) return "max_line_bytes must be at least 1024";
  if (max_output_bytes < 4096) return "max_output_bytes must be at least 4096";
  if (max_pending_requests == 0) return "max_pending_requests must be at least 1";
  if (max_connections == 0) return "max_connections must be at least 1";
  if (default_timeout_ms == 0 || max_timeout_ms == 0) return "timeouts must be > 0 ms";
  return "";
}

struct Connection {
  int fd = -1;
  uid_t uid = 0;

  // I/O thread only.
  std::string in;
  size_t scanned = 0;  // bytes of `in` known to hold no '\n'

  std::mutex mu;  // guards everything below (and fd writes/close)
  std::deque<std::string> lines;
  bool busy = false;
  bool parked = false;
  bool reading = true;
  bool input_eof = false;
  bool dead = false;
  bool close_after_flush = false;
  bool in_epoll = false;
  uint32_t armed = 0;
  std::string out;
  size_t out_off = 0;
  Clock::time_point last_progress;

  // The ask in progress (owned by whoever holds the job).
  std::unique_ptr<AskCursor> cursor;
  RequestId ask_id;
  uint64_t ask_count = 0;
  uint64_t ask_limit = 0;
  Clock::time_point ask_deadline;
  Clock::time_point ask_last_flush;
  std::atomic<bool> cancel{false};
  // Set by {"op":"hello","read_only":true}; never cleared. Written by the
  // worker that pumps the connection, read also where writes are routed to
  // the writers (TakeWrite), hence atomic.
  std::atomic<bool> read_only{false};
  // The ask's query text and CPU time so far (for the slow-ask memo), whether
  // it holds a slow slot, and an ask decoded but waiting in the slow queue.
  std::string ask_query;
  double ask_cpu_ms = 0;
  bool slow_slot = false;
  std::optional<std::pair<RequestId, AskRequest>> deferred;

  size_t Pending() const { return out.size() - out_off; }
};

using ConnPtr = std::shared_ptr<Connection>;

class Server::Impl {
 public:
  Impl(Backend* backend, ServerOptions options) : backend_(backend), opt_(std::move(options)) {}
  ~Impl() { Shutdown(); }

  Status Bind();
  void StartThreads();
  void RequestStop() {
    stop_requested_.store(true);
    uint64_t one = 1;
    ssize_t n = write(wake_fd_, &one, sizeof one);
    (void)n;
  }
  Status Wait() {
    std::lock_guard<std::mutex> lock(wait_mu_);
    if (io_thread_.joinable()) io_thread_.join();
    return fatal_;
  }
  void Shutdown() {
    if (io_thread_.joinable()) {
      RequestStop();
      (void)Wait();
    } else {
      // Start failed after (part of) Bind: undo what it did.
      if (listen_fd_ >= 0) close(listen_fd_);
      struct stat st {};
      if (socket_ino_ != 0 && stat(opt_.socket_path.c_str(), &st) == 0 && st.st_ino == socket_ino_)
        unlink(opt_.socket_path.c_str());
      if (lock_fd_ >= 0) {
        unlink(lock_path_.c_str());
        close(lock_fd_);
      }
      listen_fd_ = lock_fd_ = -1;
    }
    if (wake_fd_ >= 0) close(wake_fd_);
    if (epoll_fd_ >= 0) close(epoll_fd_);
    wake_fd_ = epoll_fd_ = -1;
  }

  const std::string& path() const { return opt_.socket_path; }
  ServerCounters counters() const {
    ServerCounters c;
    c.connections_accepted = accepted_.load();
    c.connections_refused = refused_.load();
    c.requests = requests_.load();
    c.errors = errors_.load();
    c.asks_cancelled = cancelled_.load();
    c.lines_too_large = too_large_.load();
    c.open_connections = open_.load();
    return c;
  }

 private:
  // --- I/O thread ---
  void IoLoop();
  void AcceptAll();
  void OnEvent(const ConnPtr& c, uint32_t events);
  void ReadInput(const ConnPtr& c);
  void MarkDead(const ConnPtr& c, std::unique_lock<std::mutex>& lock);
  bool MaybeClose(const ConnPtr& c);
  void CloseLocked(Connection* c);
  void CheckStalls();
  void FinishStop();

  // --- shared ---
  void Rearm(Connection* c);        // needs c->mu
  bool FlushLocked(Connection* c);  // needs c->mu; false on a write error
  // Appends reply bytes; returns the unsent size after trying to write.
  size_t Send(Connection* c, std::string_view data);
  void NotifyIo(const ConnPtr& c);
  void SubmitWork(ConnPtr c);
  // With c->mu held (by `lock`) and c busy: hands the connection to the
  // writer queue when its next request is a write, else to the ask queue.
  void Dispatch(const ConnPtr& c, std::unique_lock<std::mutex>& lock);
  // Takes the next request off c->lines when it is a write (needs c->mu).
  bool TakeWrite(Connection* c, Request* out);

  // --- workers / writer ---
  void WorkerLoop();
  void WriterLoop();
  void Pump(const ConnPtr& c);
  // Runs the current ask; true when it finished, false when parked.
  bool ContinueAsk(const ConnPtr& c);
  void StartAsk(const ConnPtr& c, const RequestId& id, AskRequest ask);
  // Runs a decoded ask to its end (true) or until parked (false), holding a
  // slow slot when its text is known slow; false also when it was deferred
  // to the slow queue because no slot is free.
  bool RunAsk(const ConnPtr& c, const RequestId& id, AskRequest ask);
  // After an ask ran on a worker (finished, or parked with ask_cpu_ms so
  // far): learns whether its text is slow and gives back its slow slot.
  void EndAsk(const ConnPtr& c, bool finished);
  size_t SlowLimit() const {
    const size_t n = workers_.size();
    if (opt_.slow_ask_workers != 0) return std::min(opt_.slow_ask_workers, n);
    return n > 1 ? n - 1 : 1;
  }
  void RunWrite(const ConnPtr& c, const Request& req);
  void ReplyError(Connection* c, const RequestId& id, ErrorCode code, std::string_view msg) {
    errors_.fetch_add(1, std::memory_order_relaxed);
    std::string line;
    AppendError(id, code, msg, &line);
    Send(c, line);
  }

  Backend* backend_;
  ServerOptions opt_;
  int listen_fd_ = -1, lock_fd_ = -1, wake_fd_ = -1, epoll_fd_ = -1;
  ino_t socket_ino_ = 0;
  std::string lock_path_;
  std::atomic<bool> stop_requested_{false};
  bool stopping_ = false;  // I/O thread
  Clock::time_point stop_deadline_;
  Clock::time_point last_stall_check_;

  std::unordered_map<int, ConnPtr> conns_;  // I/O thread
  std::mutex check_mu_;
  std::vector<ConnPtr> to_check_;

  std::mutex work_mu_;
  std::condition_variable work_cv_;
  std::deque<ConnPtr> work_;
  std::deque<ConnPtr> slow_work_;  // connections with a deferred slow ask
  size_t slow_running_ = 0;        // slow slots taken
  std::mutex slow_mu_;
  std::unordered_set<std::string> slow_texts_;  // query texts that ran slow last time
  std::deque<std::pair<ConnPtr, Request>> writes_;
  std::condition_variable write_cv_;
  bool workers_stop_ = false;
  std::vector<std::thread> workers_;
  std::vector<std::thread> writers_;
  std::thread io_thread_;
  std::mutex wait_mu_;
  Status fatal_;

  std::atomic<uint64_t> accepted_{0}, refused_{0}, requests_{0}, errors_{0}, cancelled_{0},
      too_large_{0};
  std::atomic<size_t> open_{0};
};

// ---------------------------------------------------------------- binding

Status Server::Impl::Bind() {
  const std::string& path = opt_.socket_path;
  std::string dir = ParentDir(path);
  struct stat st {};
  if (stat(dir.c_str(), &st) != 0)
    return NotFoundError("socket directory '" + dir + "': " + std::strerror(errno) +
                         ": create it (mode 0700) or choose another --socket");
  if (!S_ISDIR(st.st_mode)) return InvalidArgumentError("'" + dir + "' is not a directory");
  if ((st.st_mode & S_IWOTH) && !(st.st_mode & S_ISVTX))
    return PermissionDeniedError("socket directory '" + dir +
                                 "' is world-writable and not sticky, so anyone could replace "
                                 "the socket: use a private directory (e.g. $XDG_RUNTIME_DIR)");

  // The lock tells a live server from a stale socket. Re-check the inode after
  // locking: a server stopping at the same moment may have unlinked it.
  lock_path_ = path + ".lock";
  for (int attempt = 0;; ++attempt) {
    lock_fd_ = open(lock_path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0600);
    if (lock_fd_ < 0) return IOError(Errno(("cannot open lock file '" + lock_path_ + "'").c_str()));
    if (flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
      int e = errno;
      close(lock_fd_);
      lock_fd_ = -1;
      if (e == EWOULDBLOCK)
        return AlreadyExistsError("another somkb server is running on '" + path + "' (it holds " +
                                  lock_path_ + "): stop it first or choose another --socket");
      return IOError("cannot lock '" + lock_path_ + "': " + std::strerror(e));
    }
    struct stat a {
    }, b{};
    if (fstat(lock_fd_, &a) == 0 && stat(lock_path_.c_str(), &b) == 0 && a.st_ino == b.st_ino &&
        a.st_dev == b.st_dev)
      break;
    close(lock_fd_);
    lock_fd_ = -1;
    if (attempt > 10)
      return IOError("lock file '" + lock_path_ + "' keeps changing: is another server starting?");
  }

  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);

  struct stat ps {};
  if (lstat(path.c_str(), &ps) == 0) {
    if (!S_ISSOCK(ps.st_mode))
      return AlreadyExistsError(
          "'" + path + "' exists and is not a socket: remove it or choose another --socket");
    // Holding the lock, a socket here is stale unless a server without our
    // lock (an old version) still answers on it.
    int probe = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (probe < 0) return IOError(Errno("socket"));
    int rc = connect(probe, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
    int e = errno;
    close(probe);
    if (rc == 0)
      return AlreadyExistsError("a server is answering on '" + path +
                                "': stop it first or choose another --socket");
    if (e != ECONNREFUSED && e != ENOENT)
      return IOError("cannot probe existing socket '" + path + "': " + std::strerror(e));
    if (unlink(path.c_str()) != 0 && errno != ENOENT)
      return IOError(Errno(("cannot remove stale socket '" + path + "'").c_str()));
  }

  listen_fd_ = socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) return IOError(Errno("socket"));
  // Linux creates the socket file with the socket inode's mode (minus umask),
  // so 0600 holds from the first instant; the chmod below makes sure.
  (void)fchmod(listen_fd_, 0600);
  if (bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0)
    return IOError(Errno(("cannot bind '" + path + "'").c_str()));
  if (chmod(path.c_str(), 0600) != 0) return IOError(Errno(("chmod '" + path + "'").c_str()));
  if (stat(path.c_str(), &ps) != 0 || (ps.st_mode & 077) != 0)
    return PermissionDeniedError("socket '" + path + "' could not be made private (mode 0600)");
  socket_ino_ = ps.st_ino;
  if (listen(listen_fd_, 512) != 0) return IOError(Errno("listen"));

  wake_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  epoll_fd_ = epoll_create1(EPOLL_CLOEXEC);
  if (wake_fd_ < 0 || epoll_fd_ < 0) return IOError(Errno("epoll/eventfd"));
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.fd = listen_fd_;
  if (epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, listen_fd_, &ev) != 0) return IOError(Errno("epoll_ctl"));
  ev.data.fd = wake_fd_;
  if (epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, wake_fd_, &ev) != 0) return IOError(Errno("epoll_ctl"));
  return Status::Ok();
}

void Server::Impl::StartThreads() {
  size_t n = opt_.workers;
  if (n == 0) n = std::max<size_t>(2, std::thread::hardware_concurrency());
  for (size_t i = 0; i < n; ++i) workers_.emplace_back([this] { WorkerLoop(); });
  const size_t w = opt_.writers == 0 ? 1 : opt_.writers;
  for (size_t i = 0; i < w; ++i) writers_.emplace_back([this] { WriterLoop(); });
  io_thread_ = std::thread([this] { IoLoop(); });
}

// ---------------------------------------------------------------- output

void Server::Impl::Rearm(Connection* c) {
  if (c->fd < 0 || !c->in_epoll) return;
  uint32_t want = 0;
  if (c->reading && !c->input_eof) want |= EPOLLIN | EPOLLRDHUP;
  if (c->Pending() > 0) want |= EPOLLOUT;
  if (want == c->armed) return;
  epoll_event ev{};
  ev.events = want;
  ev.data.fd = c->fd;
  if (epoll_ctl(epoll_fd_, EPOLL_CTL_MOD, c->fd, &ev) == 0) c->armed = want;
}

bool Server::Impl::FlushLocked(Connection* c) {
  while (c->Pending() > 0 && c->fd >= 0) {
    ssize_t n = send(c->fd, c->out.data() + c->out_off, c->Pending(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      c->out_off += static_cast<size_t>(n);
      c->last_progress = Clock::now();
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
    return false;
  }
  if (c->out_off == c->out.size()) {
    c->out.clear();
    c->out_off = 0;
  } else if (c->out_off > (1u << 16) && c->out_off * 2 > c->out.size()) {
    c->out.erase(0, c->out_off);
    c->out_off = 0;
  }
  return true;
}

size_t Server::Impl::Send(Connection* c, std::string_view data) {
  std::unique_lock<std::mutex> lock(c->mu);
  if (c->dead || c->fd < 0) return 0;
  if (c->Pending() == 0) c->last_progress = Clock::now();
  c->out.append(data);
  if (!(c->armed & EPOLLOUT)) {
    if (!FlushLocked(c)) {
      // The I/O thread sees the error (EPOLLERR/HUP) and drops the connection.
      c->cancel.store(true);
      c->out.clear();
      c->out_off = 0;
      return 0;
    }
    Rearm(c);
  }
  return c->Pending();
}

void Server::Impl::NotifyIo(const ConnPtr& c) {
  {
    std::lock_guard<std::mutex> lock(check_mu_);
    to_check_.push_back(c);
  }
  uint64_t one = 1;
  ssize_t n = write(wake_fd_, &one, sizeof one);
  (void)n;
}

void Server::Impl::SubmitWork(ConnPtr c) {
  {
    std::lock_guard<std::mutex> lock(work_mu_);
    work_.push_back(std::move(c));
  }
  work_cv_.notify_one();
}

bool Server::Impl::TakeWrite(Connection* c, Request* out) {
  // Decoding here runs on the I/O thread or a writer: only small lines, and
  // only those that can name a write op (asks are the hot path).
  constexpr size_t kMaxRoutedLine = 64u << 10;
  // A read-only server or connection refuses writes in Pump, with the reply
  // that names why: such lines never take the writers' fast path.
  if (opt_.read_only || c->read_only || c->dead || c->close_after_flush || c->lines.empty())
    return false;
  const std::string& line = c->lines.front();
  if (line.size() > kMaxRoutedLine) return false;
  bool names_write = false;
  for (const char* op : {"\"tell\"", "\"perceive\"", "\"forget\"", "\"load\"", "\"import\""})
    names_write = names_write || line.find(op) != std::string::npos;
  if (!names_write) return false;
  auto decoded = DecodeRequest(line);
  auto* req = std::get_if<Request>(&decoded);
  if (req == nullptr || !req->IsWrite()) return false;
  *out = std::move(*req);
  c->lines.pop_front();
  requests_.fetch_add(1, std::memory_order_relaxed);
  if (!c->reading && !c->input_eof && !stop_requested_.load() &&
      c->lines.size() < opt_.max_pending_requests / 2 + 1) {
    c->reading = true;
    Rearm(c);
  }
  return true;
}

void Server::Impl::Dispatch(const ConnPtr& c, std::unique_lock<std::mutex>& lock) {
  if (c->dead || c->close_after_flush || c->lines.empty()) {
    // Nothing more to run (as at the end of Pump): the connection is idle
    // again without a turn in the ask queue, so its next tell comes straight
    // here even while every worker is busy.
    c->busy = false;
    c->lines.clear();
    const bool notify = c->dead || c->input_eof || c->close_after_flush || stop_requested_.load();
    lock.unlock();
    if (notify) NotifyIo(c);
    return;
  }
  Request req;
  const bool write = TakeWrite(c.get(), &req);
  lock.unlock();
  if (!write) {
    SubmitWork(c);
    return;
  }
  {
    std::lock_guard<std::mutex> w(work_mu_);
    writes_.emplace_back(c, std::move(req));
  }
  write_cv_.notify_one();
}

// ---------------------------------------------------------------- I/O thread

void Server::Impl::IoLoop() {
  std::vector<epoll_event> events(256);
  for (;;) {
    if (stop_requested_.load() && !stopping_) {
      stopping_ = true;
      stop_deadline_ = Clock::now() + opt_.drain_timeout;
      epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, listen_fd_, nullptr);
      close(listen_fd_);
      listen_fd_ = -1;
      struct stat st {};
      if (stat(opt_.socket_path.c_str(), &st) == 0 && st.st_ino == socket_ino_)
        unlink(opt_.socket_path.c_str());
      for (auto& [fd, c] : conns_) {
        std::lock_guard<std::mutex> lock(c->mu);
        c->reading = false;
        Rearm(c.get());
      }
    }
    if (stopping_) {
      std::vector<ConnPtr> all;
      for (auto& [fd, c] : conns_) all.push_back(c);
      for (auto& c : all) MaybeClose(c);
      if (conns_.empty()) break;
      if (Clock::now() > stop_deadline_) {
        for (auto& c : all) c->cancel.store(true);
        // Give cancelled asks a moment, then drop what is left.
        bool idle = true;
        for (auto& c : all) {
          std::lock_guard<std::mutex> lock(c->mu);
          if (c->busy && !c->parked) idle = false;
        }
        if (idle || Clock::now() > stop_deadline_ + std::chrono::seconds(5)) break;
      }
    }
    int n =
        epoll_wait(epoll_fd_, events.data(), static_cast<int>(events.size()), stopping_ ? 20 : 500);
    if (n < 0 && errno != EINTR) {
      fatal_ = IOError(Errno("epoll_wait"));
      break;
    }
    for (int i = 0; i < n; ++i) {
      int fd = events[i].data.fd;
      if (fd == listen_fd_) {
        AcceptAll();
      } else if (fd == wake_fd_) {
        uint64_t v;
        ssize_t r = read(wake_fd_, &v, sizeof v);
        (void)r;
      } else {
        auto it = conns_.find(fd);
        if (it != conns_.end()) OnEvent(it->second, events[i].events);
      }
    }
    std::vector<ConnPtr> check;
    {
      std::lock_guard<std::mutex> lock(check_mu_);
      check.swap(to_check_);
    }
    for (auto& c : check) MaybeClose(c);
    CheckStalls();
  }
  FinishStop();
}

void Server::Impl::FinishStop() {
  {
    std::lock_guard<std::mutex> lock(work_mu_);
    workers_stop_ = true;
  }
  work_cv_.notify_all();
  write_cv_.notify_all();
  for (auto& c : conns_) c.second->cancel.store(true);
  for (auto& t : workers_) t.join();
  for (auto& t : writers_) t.join();
  for (auto& [fd, c] : conns_) {
    std::lock_guard<std::mutex> lock(c->mu);
    FlushLocked(c.get());
    CloseLocked(c.get());
  }
  conns_.clear();
  open_.store(0);
  if (listen_fd_ >= 0) {
    close(listen_fd_);
    listen_fd_ = -1;
    struct stat st {};
    if (stat(opt_.socket_path.c_str(), &st) == 0 && st.st_ino == socket_ino_)
      unlink(opt_.socket_path.c_str());
  }
  if (lock_fd_ >= 0) {
    unlink(lock_path_.c_str());
    close(lock_fd_);
    lock_fd_ = -1;
  }
}

void Server::Impl::AcceptAll() {
  for (;;) {
    int fd = accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) {
      if (errno == EINTR || errno == ECONNABORTED) continue;
      return;  // EAGAIN, or EMFILE and friends: retry on the next event
    }
    ucred cred{};
    socklen_t len = sizeof cred;
    std::string refuse;
    if (getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &cred, &len) != 0) {
      refuse.clear();
      AppendError(nullptr, ErrorCode::kPermissionDenied, "cannot read the peer's credentials",
                  &refuse);
    } else if (cred.uid != geteuid() && !opt_.allow_other_uids) {
      AppendError(nullptr, ErrorCode::kPermissionDenied,
                  "uid " + std::to_string(cred.uid) + " may not use this server (it runs as uid " +
                      std::to_string(geteuid()) + "; start it with --allow-other-users to permit)",
                  &refuse);
    } else if (conns_.size() >= opt_.max_connections) {
      AppendError(nullptr, ErrorCode::kBusy,
                  "the server has " + std::to_string(conns_.size()) +
                      " connections, its limit: close idle connections or retry later",
                  &refuse);
    }
    if (!refuse.empty()) {
      refused_.fetch_add(1);
      ssize_t w = send(fd, refuse.data(), refuse.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      (void)w;
      close(fd);
      continue;
    }
    auto c = std::make_shared<Connection>();
    c->fd = fd;
    c->uid = cred.uid;
    c->last_progress = Clock::now();
    epoll_event ev{};
    ev.events = EPOLLIN | EPOLLRDHUP;
    ev.data.fd = fd;
    if (epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, fd, &ev) != 0) {
      close(fd);
      continue;
    }
    c->in_epoll = true;
    c->armed = ev.events;
    conns_[fd] = c;
    accepted_.fetch_add(1);
    open_.store(conns_.size());
  }
}

void Server::Impl::MarkDead(const ConnPtr& c, std::unique_lock<std::mutex>& lock) {
  (void)lock;
  if (c->dead) return;
  c->dead = true;
  c->cancel.store(true);
  c->lines.clear();
  c->out.clear();
  c->out_off = 0;
  if (c->in_epoll) {
    epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, c->fd, nullptr);
    c->in_epoll = false;
  }
  if (c->parked) {
    c->parked = false;
    SubmitWork(c);  // a worker drops the cursor
  }
}

void Server::Impl::OnEvent(const ConnPtr& c, uint32_t events) {
  if (events & (EPOLLHUP | EPOLLERR)) {
    std::unique_lock<std::mutex> lock(c->mu);
    // Answer what already arrived if only our direction is gone? No: HUP on
    // a Unix socket means the peer closed both directions.
    MarkDead(c, lock);
    lock.unlock();
    MaybeClose(c);
    return;
  }
  if (events & EPOLLOUT) {
    std::unique_lock<std::mutex> lock(c->mu);
    if (!FlushLocked(c.get())) {
      MarkDead(c, lock);
    } else {
      Rearm(c.get());
      if (c->parked && c->Pending() <= opt_.max_output_bytes / 2) {
        c->parked = false;
        SubmitWork(c);
      }
    }
  }
  if (events & (EPOLLIN | EPOLLRDHUP)) ReadInput(c);
  MaybeClose(c);
}

// Moves the complete lines of c->in into `lines`; false when a line (complete
// or not) is longer than `max`. Each byte is scanned once.
static bool ExtractLines(Connection* c, size_t max, std::vector<std::string>* lines) {
  size_t start = 0;
  for (;;) {
    size_t from = std::max(start, c->scanned);
    const void* hit =
        from < c->in.size() ? std::memchr(c->in.data() + from, '\n', c->in.size() - from) : nullptr;
    if (hit == nullptr) break;
    size_t nl = static_cast<size_t>(static_cast<const char*>(hit) - c->in.data());
    size_t len = nl - start;
    if (len > max) return false;
    if (len > 0 && c->in[nl - 1] == '\r') --len;
    if (len > 0) lines->emplace_back(c->in, start, len);
    start = nl + 1;
  }
  c->in.erase(0, start);
  c->scanned = c->in.size();
  return c->in.size() <= max;
}

void Server::Impl::ReadInput(const ConnPtr& c) {
  char buf[1 << 16];
  size_t budget = 1u << 20;  // per event, so one client cannot hog the loop
  bool eof = false;
  bool too_large = false;
  std::vector<std::string> lines;
  while (budget > 0) {
    ssize_t n = recv(c->fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n > 0) {
      c->in.append(buf, static_cast<size_t>(n));
      budget -= std::min(budget, static_cast<size_t>(n));
      if (!ExtractLines(c.get(), opt_.max_line_bytes, &lines)) {
        too_large = true;
        break;
      }
      // Read on to EAGAIN even after a short read: stopping early missed a
      // peer's close that follows its request (the disconnect test failed
      // under ASan), and a missed close leaves its ask uncancelled.
      continue;
    }
    if (n == 0) {
      eof = true;
      break;
    }
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) break;
    std::unique_lock<std::mutex> lock(c->mu);
    MarkDead(c, lock);
    return;
  }
  std::unique_lock<std::mutex> lock(c->mu);
  if (c->dead || c->close_after_flush) return;
  for (auto& l : lines) c->lines.push_back(std::move(l));
  if (too_large) {
    too_large_.fetch_add(1);
    c->in.clear();
    c->in.shrink_to_fit();
    c->lines.clear();
    c->cancel.store(true);
    c->close_after_flush = true;
    c->reading = false;
    errors_.fetch_add(1);
    std::string line;
    AppendError(nullptr, ErrorCode::kTooLarge,
                "a request line is longer than " + std::to_string(opt_.max_line_bytes) +
                    " bytes; the connection is closed: send smaller requests (split big tells "
                    "into batches) or raise the server's --max-line-bytes",
                &line);
    c->out.append(line);
    if (!FlushLocked(c.get())) MarkDead(c, lock);
    Rearm(c.get());
    return;
  }
  if (eof) c->input_eof = true;
  if (c->lines.size() >= opt_.max_pending_requests || stopping_) c->reading = false;
  Rearm(c.get());
  if (!c->busy && !c->lines.empty()) {
    c->busy = true;
    Dispatch(c, lock);
  }
}

void Server::Impl::CloseLocked(Connection* c) {
  if (c->fd < 0) return;
  if (c->in_epoll) epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, c->fd, nullptr);
  c->in_epoll = false;
  close(c->fd);
  c->fd = -1;
  c->dead = true;
}

bool Server::Impl::MaybeClose(const ConnPtr& c) {
  std::unique_lock<std::mutex> lock(c->mu);
  if (c->fd < 0) return true;
  bool idle = !c->busy && c->lines.empty();
  bool close_now = false;
  if (c->dead && !c->busy) close_now = true;
  if (idle && c->Pending() == 0 && (c->input_eof || c->close_after_flush || stopping_))
    close_now = true;
  if (c->close_after_flush && !c->busy && c->Pending() == 0) close_now = true;
  if (!close_now) return false;
  int fd = c->fd;
  CloseLocked(c.get());
  lock.unlock();
  conns_.erase(fd);
  open_.store(conns_.size());
  return true;
}

void Server::Impl::CheckStalls() {
  auto now = Clock::now();
  if (now - last_stall_check_ < std::chrono::milliseconds(100)) return;
  last_stall_check_ = now;
  std::vector<ConnPtr> stalled;
  for (auto& [fd, c] : conns_) {
    std::unique_lock<std::mutex> lock(c->mu);
    if (c->Pending() > 0 && now - c->last_progress > opt_.write_stall_timeout) {
      MarkDead(c, lock);
      stalled.push_back(c);
    }
  }
  for (auto& c : stalled) MaybeClose(c);
}

// ---------------------------------------------------------------- workers

void Server::Impl::WorkerLoop() {
  // Asks may yield the CPU to the I/O thread and the writers (raising one's
  // own nice value needs no privilege), so that under a saturating ask load
  // a tell runs as soon as it arrives; it also lowers asks against other
  // processes, hence an option.
  if (opt_.ask_nice > 0) {
    const auto tid = static_cast<id_t>(syscall(SYS_gettid));
    errno = 0;
    const int nice_now = getpriority(PRIO_PROCESS, tid);
    if (errno == 0) (void)setpriority(PRIO_PROCESS, tid, std::min(19, nice_now + opt_.ask_nice));
  }
  for (;;) {
    ConnPtr c;
    {
      std::unique_lock<std::mutex> lock(work_mu_);
      auto slow_ready = [&] { return !slow_work_.empty() && slow_running_ < SlowLimit(); };
      // On stop, a deferred slow ask still runs once a slot is free (every
      // request received is answered).
      work_cv_.wait(lock, [&] {
        return !work_.empty() || slow_ready() || (workers_stop_ && slow_work_.empty());
      });
      if (slow_ready()) {
        // A slot is free: the oldest deferred slow ask goes first, so slow
        // asks are delayed only while the slots are busy, never starved.
        c = std::move(slow_work_.front());
        slow_work_.pop_front();
        ++slow_running_;
        c->slow_slot = true;
      } else if (!work_.empty()) {
        c = std::move(work_.front());
        work_.pop_front();
      } else {
        return;
      }
    }
    try {
      Pump(c);
    } catch (const std::exception& e) {
      // Backends must not throw; if one does, answer and go on.
      c->cursor.reset();
      c->deferred.reset();
      EndAsk(c, /*finished=*/false);
      ReplyError(c.get(), c->ask_id, ErrorCode::kInternal,
                 std::string("internal error: ") + e.what());
      std::lock_guard<std::mutex> lock(c->mu);
      c->busy = false;
      NotifyIo(c);
    }
  }
}

void Server::Impl::Pump(const ConnPtr& c) {
  int served = 0;
  if (c->deferred) {
    // Back from the slow queue, holding a slot.
    auto [id, ask] = std::move(*c->deferred);
    c->deferred.reset();
    if (!RunAsk(c, id, std::move(ask))) return;
    served = 1;
  } else if (c->cursor) {
    // Resumed after parking: the rest runs without a slot (the slot was given
    // back when it parked, as the client may read slowly).
    c->ask_cpu_ms -= ThreadCpuMs();
    const bool finished = ContinueAsk(c);
    c->ask_cpu_ms += ThreadCpuMs();
    EndAsk(c, finished);
    if (!finished) return;  // parked again
  }
  for (;; ++served) {
    std::string line;
    {
      std::unique_lock<std::mutex> lock(c->mu);
      // One request per turn: connections take turns fairly in the ask queue.
      if (c->dead || c->close_after_flush || c->lines.empty() || served >= 1) {
        if (!c->dead && !c->close_after_flush && !c->lines.empty()) {
          lock.unlock();
          SubmitWork(c);  // let other connections have a turn
          return;
        }
        c->busy = false;
        c->lines.clear();
        bool notify =
            c->dead || c->input_eof || c->close_after_flush || stopping_ || stop_requested_.load();
        lock.unlock();
        if (notify) NotifyIo(c);
        return;
      }
      line = std::move(c->lines.front());
      c->lines.pop_front();
      if (!c->reading && !c->input_eof && !stop_requested_.load() &&
          c->lines.size() < opt_.max_pending_requests / 2 + 1) {
        c->reading = true;
        Rearm(c.get());
      }
    }
    requests_.fetch_add(1, std::memory_order_relaxed);
    auto decoded = DecodeRequest(line);
    if (auto* err = std::get_if<DecodeError>(&decoded)) {
      ReplyError(c.get(), err->id, err->code, err->message);
      continue;
    }
    Request& req = std::get<Request>(decoded);
    if (req.IsWrite() && opt_.read_only) {
      ReplyError(c.get(), req.id, ErrorCode::kReadOnly,
                 "this server is read-only (serve --read-only): it refuses tell, forget, "
                 "perceive, load and import; send writes to a server started without it");
      continue;
    }
    if (req.IsWrite() && c->read_only) {
      ReplyError(c.get(), req.id, ErrorCode::kReadOnly,
                 "this connection declared itself read-only (hello with \"read_only\":true): it "
                 "refuses tell, forget, perceive, load and import; send writes on another "
                 "connection");
      continue;
    }
    if (auto* hello = std::get_if<HelloRequest>(&req.body)) {
      if (c->read_only && !hello->read_only) {
        ReplyError(c.get(), req.id, ErrorCode::kReadOnly,
                   "this connection is already read-only and stays so: open another connection "
                   "to write");
        continue;
      }
      c->read_only = c->read_only || hello->read_only;
      std::string out;
      AppendDoneFields(req.id, {{"protocol", 1}, {"read_only", c->read_only || opt_.read_only}},
                       &out);
      Send(c.get(), out);
      continue;
    }
    if (req.IsWrite()) {
      {
        std::lock_guard<std::mutex> lock(work_mu_);
        writes_.emplace_back(c, std::move(req));
      }
      write_cv_.notify_one();
      return;  // the writer resubmits the connection
    }
    if (std::holds_alternative<StatsRequest>(req.body)) {
      auto stats = backend_->Stats();
      if (!stats.ok()) {
        ReplyError(c.get(), req.id, ErrorCodeFromStatus(stats.status(), false),
                   stats.status().message());
        continue;
      }
      nlohmann::json s = std::move(stats).value();
      ServerCounters k = counters();
      s["server"] = {{"connections_accepted", k.connections_accepted},
                     {"connections_refused", k.connections_refused},
                     {"open_connections", k.open_connections},
                     {"requests", k.requests},
                     {"errors", k.errors},
                     {"asks_cancelled", k.asks_cancelled},
                     {"lines_too_large", k.lines_too_large}};
      std::string out;
      AppendDoneWith(req.id, "stats", s, &out);
      Send(c.get(), out);
      continue;
    }
    if (!RunAsk(c, req.id, std::get<AskRequest>(std::move(req.body)))) return;
  }
}

bool Server::Impl::RunAsk(const ConnPtr& c, const RequestId& id, AskRequest ask) {
  if (opt_.slow_ask_ms > 0 && !c->slow_slot) {
    bool slow;
    {
      std::lock_guard<std::mutex> lock(slow_mu_);
      slow = slow_texts_.count(ask.query) != 0;
    }
    if (slow) {
      std::unique_lock<std::mutex> lock(work_mu_);
      if (slow_running_ >= SlowLimit()) {
        c->deferred.emplace(id, std::move(ask));
        slow_work_.push_back(c);
        return false;
      }
      ++slow_running_;
      c->slow_slot = true;
    }
  }
  c->ask_query = ask.query;
  c->ask_cpu_ms = -ThreadCpuMs();
  StartAsk(c, id, std::move(ask));
  const bool finished = !c->cursor || ContinueAsk(c);
  c->ask_cpu_ms += ThreadCpuMs();
  EndAsk(c, finished);
  return finished;
}

void Server::Impl::EndAsk(const ConnPtr& c, bool finished) {
  if (opt_.slow_ask_ms > 0 && !c->ask_query.empty() &&
      (finished || c->ask_cpu_ms > opt_.slow_ask_ms)) {
    const bool slow = c->ask_cpu_ms > opt_.slow_ask_ms;
    std::lock_guard<std::mutex> lock(slow_mu_);
    if (slow) {
      // A bound on the memo: clients asking ever new slow texts forget the old ones.
      if (slow_texts_.size() >= 4096) slow_texts_.clear();
      slow_texts_.insert(c->ask_query);
    } else {
      slow_texts_.erase(c->ask_query);
    }
  }
  if (finished) c->ask_query.clear();
  if (!c->slow_slot) return;
  c->slow_slot = false;
  {
    std::lock_guard<std::mutex> lock(work_mu_);
    --slow_running_;
  }
  work_cv_.notify_one();
}

void Server::Impl::StartAsk(const ConnPtr& c, const RequestId& id, AskRequest ask) {
  uint32_t timeout = ask.timeout_ms.value_or(opt_.default_timeout_ms);
  timeout = std::min(timeout, opt_.max_timeout_ms);
  AskSpec spec;
  spec.query = std::move(ask.query);
  spec.deadline = Clock::now() + std::chrono::milliseconds(timeout);
  spec.time = ask.time;
  spec.text_format = ask.text_format;
  spec.read_only = ask.read_only || opt_.read_only || c->read_only;
  spec.file_access = opt_.allow_file_access;
  spec.max_inferences = opt_.max_inferences;
  spec.max_memory_bytes = opt_.max_memory_bytes;
  spec.cancel = &c->cancel;
  c->ask_id = id;
  c->ask_count = 0;
  c->ask_limit = ask.limit;
  c->ask_deadline = spec.deadline;
  c->ask_last_flush = Clock::now();
  auto cursor = backend_->Ask(spec);
  if (!cursor.ok()) {
    ReplyError(c.get(), id, ErrorCodeFromStatus(cursor.status(), true), cursor.status().message());
    return;
  }
  c->cursor = std::move(cursor).value();
}

bool Server::Impl::ContinueAsk(const ConnPtr& c) {
  std::string buf;
  auto finish = [&](std::optional<Status> error) {
    c->cursor.reset();
    if (error) {
      errors_.fetch_add(1, std::memory_order_relaxed);
      AppendError(c->ask_id, ErrorCodeFromStatus(*error, true), error->message(), &buf);
    } else {
      AppendDone(c->ask_id, c->ask_count, &buf);
    }
    if (!c->cancel.load()) Send(c.get(), buf);
    return true;
  };
  for (;;) {
    if (c->cancel.load()) {
      cancelled_.fetch_add(1, std::memory_order_relaxed);
      c->cursor.reset();
      return true;
    }
    if (c->ask_limit != 0 && c->ask_count >= c->ask_limit) return finish(std::nullopt);
    auto now = Clock::now();
    if (now > c->ask_deadline)
      return finish(
          DeadlineExceededError("the query ran past its time limit: narrow the goal or "
                                "raise timeout_ms"));
    // Stream: what was found is sent before a slow search goes on.
    if (!buf.empty() &&
        (buf.size() >= (1u << 15) || now - c->ask_last_flush > std::chrono::milliseconds(1))) {
      size_t pending = Send(c.get(), buf);
      buf.clear();
      c->ask_last_flush = now;
      if (pending > opt_.max_output_bytes) {
        std::lock_guard<std::mutex> lock(c->mu);
        if (!c->dead && c->Pending() > opt_.max_output_bytes) {
          c->parked = true;
          return false;
        }
      }
    }
    // The solution is written in place, after its line's start.
    const size_t mark = buf.size();
    AppendSolutionStart(c->ask_id, &buf);
    auto more = c->cursor->NextJson(&buf);
    if (!more.ok() || !*more) buf.resize(mark);
    if (!more.ok()) {
      if (c->cancel.load()) {
        cancelled_.fetch_add(1, std::memory_order_relaxed);
        c->cursor.reset();
        return true;
      }
      return finish(more.status());
    }
    if (!*more) return finish(std::nullopt);
    ++c->ask_count;
    AppendSolutionEnd(&buf);
  }
}

void Server::Impl::WriterLoop() {
  for (;;) {
    std::pair<ConnPtr, Request> job;
    {
      std::unique_lock<std::mutex> lock(work_mu_);
      write_cv_.wait(lock, [&] { return workers_stop_ || !writes_.empty(); });
      if (writes_.empty()) return;
      job = std::move(writes_.front());
      writes_.pop_front();
    }
    try {
      RunWrite(job.first, job.second);
    } catch (const std::exception& e) {
      ReplyError(job.first.get(), job.second.id, ErrorCode::kInternal,
                 std::string("internal error: ") + e.what());
    }
    // Go on with the connection's next request: a write stays on this path.
    std::unique_lock<std::mutex> lock(job.first->mu);
    Dispatch(job.first, lock);
  }
}

void Server::Impl::RunWrite(const ConnPtr& c, const Request& req) {
  // A write whose client left is still done: it was received whole.
  Result<WriteResult> r = std::visit(
      [&](const auto& body) -> Result<WriteResult> {
        using T = std::decay_t<decltype(body)>;
        if constexpr (std::is_same_v<T, TellRequest>)
          return backend_->Tell(body);
        else if constexpr (std::is_same_v<T, ForgetRequest>)
          return backend_->Forget(body);
        else if constexpr (std::is_same_v<T, PerceiveRequest>)
          return backend_->Perceive(body);
        else if constexpr (std::is_same_v<T, LoadRequest>)
          return backend_->Load(body);
        else if constexpr (std::is_same_v<T, ImportRequest>)
          return backend_->Import(body);
        else
          return InternalError("not a write op");
      },
      req.body);
  if (!r.ok()) {
    bool clauses = std::holds_alternative<TellRequest>(req.body) &&
                   std::get<TellRequest>(req.body).clauses.has_value();
    ReplyError(
        c.get(), req.id,
        clauses ? ErrorCodeFromStatus(r.status(), true) : ErrorCodeFromStatus(r.status(), false),
        r.status().message());
    return;
  }
  std::string out;
  if (r->extra.is_object() && !r->extra.empty()) {
    nlohmann::json fields = r->extra;
    fields["count"] = r->count;
    AppendDoneFields(req.id, fields, &out);
  } else {
    AppendDone(req.id, r->count, &out);
  }
  Send(c.get(), out);
}

// ---------------------------------------------------------------- public

Server::Server(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Server::~Server() = default;

Result<std::unique_ptr<Server>> Server::Start(Backend* backend, ServerOptions options) {
  if (backend == nullptr) return InvalidArgumentError("Server::Start needs a backend");
  if (std::string why = options.Validate(); !why.empty()) return InvalidArgumentError(why);
  auto impl = std::make_unique<Impl>(backend, std::move(options));
  SOMKB_RETURN_IF_ERROR(impl->Bind());
  impl->StartThreads();
  return std::unique_ptr<Server>(new Server(std::move(impl)));
}

void Server::RequestStop() { impl_->RequestStop(); }
Status Server::Wait() { return impl_->Wait(); }
const std::string& Server::socket_path() const { return impl_->path(); }
ServerCounters Server::counters() const { return impl_->counters(); }

namespace {
std::atomic<Server*> g_signal_server{nullptr};
extern "C" void OnStopSignal(int) {
  Server* s = g_signal_server.load();
  if (s != nullptr) s->RequestStop();
}
}  // namespace

void Server::InstallSignalHandlers(Server* server) {
  g_signal_server.store(server);
  struct sigaction sa {};
  sigemptyset(&sa.sa_mask);
  sa.sa_handler = server != nullptr ? OnStopSignal : SIG_DFL;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
}

}  // namespace somkb::server
