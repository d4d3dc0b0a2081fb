// SPDX-License-Identifier: BSD-3-Clause
//
// The library predicates KnowRob's code calls beyond the core: streams
// (open/close, reading terms and lines, writing to handles and aliases,
// stream_property/2, no descriptor left open after a query), setenv/2,
// crypt/2, process_create/3 and process_wait/2, http_open/3 against a
// local server, library(assoc), DCG rules with phrase/2,3, and
// prolog_current_frame/1 with prolog_frame_attribute/3.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "engine/engine_test_util.h"

namespace somkb::engine::testing {
namespace {

class StreamsTest : public EngineFixture {
 protected:
  void SetUp() override {
    EngineFixture::SetUp();
    dir_ = std::filesystem::temp_directory_path() /
           ("somkb_streams_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string Path(const std::string& name) { return (dir_ / name).string(); }
  // Quoted for a goal text.
  std::string Q(const std::string& name) { return "'" + Path(name) + "'"; }

  // The value of `var` in the goal's first solution ("false", "error: ...").
  std::string Val(std::string_view goal, std::string_view var) {
    std::ostringstream out;
    QueryOptions o;
    o.output = &out;
    auto q = engine_->StartQuery(goal, std::move(o));
    if (!q.ok()) return "syntax: " + q.status().message();
    Result<bool> r = q->Next();
    if (!r.ok()) return "error: " + q->exception().ToString();
    if (!*r) return "false";
    return q->value(var).ToString();
  }
  // The formal of the error the goal raises ("none" if it raises nothing).
  std::string Err(const std::string& goal) {
    return Val("catch((" + goal + "), error(E, _), true), (var(E) -> R = none ; R = E)", "R");
  }

  static size_t OpenFds() {
    size_t n = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator("/proc/self/fd")) ++n;
    return n;
  }

  std::filesystem::path dir_;
};

TEST_F(StreamsTest, WriteThenReadTermsAndLines) {
  EXPECT_EQ(Once("open(" + Q("a.pl") +
                 ", write, S), writeq(S, f('A b', [1,2])), write(S, '.'), nl(S), "
                 "print(S, g(\"x\")), write(S, '.\\n'), format(S, '~w~a~n', [line, two]), "
                 "close(S)"),
            "S = '$stream'(3)");
  std::ifstream in(Path("a.pl"));
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "f('A b',[1,2]).\ng(\"x\").\nlinetwo\n");
  EXPECT_EQ(Once("open(" + Q("a.pl") +
                 ", read, S), read_term(S, T1, []), read(S, T2), "
                 "read_line_to_string(S, Rest0), read_line_to_codes(S, L), atom_codes(A, L), "
                 "read_line_to_codes(S, E1), read(S, E2), close(S)"),
            "S = '$stream'(3), T1 = f('A b',[1,2]), T2 = g(\"x\"), Rest0 = \"\", "
            "L = [108,105,110,101,116,119,111], A = linetwo, E1 = end_of_file, E2 = end_of_file");
  // Appending, the difference-list line reader, variable_names.
  EXPECT_EQ(Once("open(" + Q("a.pl") + ", append, S), write(S, 'p(X, Y, X).'), close(S)"),
            "S = '$stream'(3)");
  EXPECT_EQ(Val("open(" + Q("a.pl") +
                    ", read, S), read(S, _), read(S, _), read_line_to_codes(S, L0, T), "
                    "read_line_to_codes(S, _), read_term(S, P, [variable_names(Vs)]), "
                    "at_end_of_stream(S), close(S), P = p(A, B, C), A == C, A \\== B, "
                    "Vs = ['X'=VX, 'Y'=VY], VX == A, VY == B, L0 = [10|T0], T0 == T, R = ok",
                "R"),
            "ok")
      << "the line left after g(\"x\"). is its newline alone";
}

TEST_F(StreamsTest, AliasesCurrentOutputAndProperties) {
  const std::string r =
      Once("open(" + Q("o.txt") +
           ", write, _, [alias(log), encoding(utf8), type(text)]), "
           "write(log, hello), nl(log), format(log, '~d~n', [42]), "
           "current_output(Old), set_output(log), write(redirected), "
           "set_output(Old), stream_property(S, alias(log)), "
           "stream_property(S, mode(M)), stream_property(S, file_name(F)), "
           "close(log), (stream_property(_, alias(log)) -> R = open ; R = closed)");
  EXPECT_EQ(r, "Old = '$stream'(1), S = '$stream'(3), M = write, F = '" +
                   std::filesystem::canonical(Path("o.txt")).string() + "', R = closed");
  std::ifstream in(Path("o.txt"));
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "hello\n42\nredirected");
  EXPECT_EQ(Output("write(user_output, x), stream_property(user_error, alias(A)), write(A)"),
            "xuser_error");
  EXPECT_EQ(Once("findall(A, stream_property(_, alias(A)), As)"),
            "As = [user_input,user_output,user_error]");
}

TEST_F(StreamsTest, IsoErrors) {
  EXPECT_EQ(Err("open(" + Q("missing.txt") + ", read, _)"),
            "existence_error(source_sink,'" + Path("missing.txt") + "')");
  EXPECT_EQ(Val("catch(open(" + Q("missing.txt") +
                    ", read, _), error(_, context(C, W)), true), "
                    "R = C-W",
                "R"),
            "open/3-'No such file or directory'");
  EXPECT_EQ(Err("open(" + Q("") + ", read, _)"),
            "permission_error(open,source_sink,'" + Path("") + "')");
  EXPECT_EQ(Err("open(_, read, _)"), "instantiation_error");
  EXPECT_EQ(Err("open(f, sideways, _)"), "domain_error(io_mode,sideways)");
  EXPECT_EQ(Err("open(f, read, s)"), "uninstantiation_error(s)");
  EXPECT_EQ(Err("open(" + Q("w") + ", write, _, [colour(red)])"),
            "domain_error(stream_option,colour(red))");
  EXPECT_EQ(Err("open(" + Q("w") + ", write, S), read_term(S, _, [])"),
            "permission_error(input,stream,'$stream'(3))");
  EXPECT_EQ(Err("open(" + Q("w") + ", read, S), write(S, x)"),
            "permission_error(output,stream,'$stream'(3))");
  EXPECT_EQ(Err("open(" + Q("w") + ", read, S), close(S), close(S)"),
            "existence_error(stream,'$stream'(3))");
  EXPECT_EQ(Err("write(nosuchalias, x)"), "existence_error(stream,nosuchalias)");
  EXPECT_EQ(Err("format(nosuchalias, x, [])"), "existence_error(stream,nosuchalias)");
  EXPECT_EQ(
      Err("open(" + Q("w") + ", read, _, [alias(a)]), open(" + Q("w") + ", read, _, [alias(a)])"),
      "permission_error(open,source_sink,alias(a))");
  EXPECT_EQ(Err("stream_property(_, colour(red))"), "domain_error(stream_property,colour(red))");
  std::ofstream(Path("bad.pl")) << "f(.\n";
  EXPECT_EQ(Err("open(" + Q("bad.pl") + ", read, S), read(S, _)").rfind("syntax_error(", 0), 0u);
}

// Streams a query left open are closed when it ends; so are its pipes.
TEST_F(StreamsTest, NoDescriptorOutlivesItsQuery) {
  std::ofstream(Path("in.txt")) << "one\ntwo\n";
  Once("true");  // the first query's own allocations
  const size_t before = OpenFds();
  for (int i = 0; i < 50; ++i) {
    ASSERT_EQ(Once("open(" + Q("in.txt") + ", read, _), open(" + Q("out.txt") +
                   ", write, W), write(W, x), open(" + Q("in.txt") + ", read, _, [alias(a)])"),
              "W = '$stream'(4)");
  }
  EXPECT_EQ(OpenFds(), before);
  // What the unclosed stream held was written out when its query ended.
  std::ifstream in(Path("out.txt"));
  std::string s;
  in >> s;
  EXPECT_EQ(s, "x");
}

TEST_F(StreamsTest, FileAccessRefusedWhereTheQueryMayNotTouchFiles) {
  QueryOptions o;
  o.file_access = false;
  std::string r = Once("open(" + Q("x.txt") + ", write, _)", o);
  EXPECT_EQ(r.rfind("error: error(permission_error(access,source_sink,'" + Path("x.txt") + "')", 0),
            0u)
      << r;
  EXPECT_NE(r.find("--allow-file-access"), std::string::npos) << r;
  EXPECT_FALSE(std::filesystem::exists(Path("x.txt")));
  QueryOptions h;
  h.file_access = false;
  r = Once("http_open('http://127.0.0.1:1/', _, [])", h);
  EXPECT_EQ(r.rfind("error: error(permission_error(access,source_sink,'http://127.0.0.1:1/')", 0),
            0u)
      << r;
}

TEST_F(StreamsTest, SetenvAndIsolation) {
  EXPECT_EQ(Once("setenv(somkb_streams_test_var, 42)"), "true");
  ASSERT_NE(std::getenv("somkb_streams_test_var"), nullptr);
  EXPECT_STREQ(std::getenv("somkb_streams_test_var"), "42");
  EXPECT_EQ(Once("unsetenv(somkb_streams_test_var)"), "true");
  EXPECT_EQ(std::getenv("somkb_streams_test_var"), nullptr);
  QueryOptions iso;
  iso.isolated = true;
  std::string r = Once("setenv(somkb_streams_test_var, 1)", iso);
  EXPECT_EQ(r.rfind("error: error(permission_error(modify,environment,somkb_streams_test_var),", 0),
            0u)
      << r;
  EXPECT_EQ(std::getenv("somkb_streams_test_var"), nullptr);
  QueryOptions iso2;
  iso2.isolated = true;
  r = Once("process_create(path(true), [], [])", iso2);
  EXPECT_EQ(r.rfind("error: error(permission_error(create,process,path(true)),", 0), 0u) << r;
}

TEST_F(StreamsTest, ProcessCreateAndWait) {
  EXPECT_EQ(Val("process_create(path(sh), ['-c', 'echo hello; echo there; exit 3'], "
                "[stdout(pipe(Out)), stdin(null), process(P)]), "
                "read_line_to_string(Out, L1), read_line_to_string(Out, L2), "
                "read_line_to_string(Out, L3), close(Out), process_wait(P, St), "
                "R = [L1, L2, L3, St]",
                "R"),
            "[\"hello\",\"there\",end_of_file,exit(3)]");
  // Without process(Pid) the process is waited for; a non-zero exit raises.
  EXPECT_EQ(Val("process_create(path(true), [], []), R = ok", "R"), "ok");
  EXPECT_EQ(Val("catch(process_create(path(false), [], []), error(E, _), true)", "E"),
            "process_error(false,exit(1))");
  EXPECT_EQ(
      Val("catch(process_create(path('no-such-program-somkb'), [], []), error(E, _), true)", "E"),
      "existence_error(source_sink,path('no-such-program-somkb'))");
  // stdin(pipe(In)): what the query writes reaches the child.
  EXPECT_EQ(Val("process_create(path(sh), ['-c', 'read x; echo got-$x'], "
                "[stdin(pipe(In)), stdout(pipe(Out)), process(P)]), "
                "write(In, abc), nl(In), close(In), read_line_to_string(Out, L), close(Out), "
                "process_wait(P, exit(C)), R = L-C",
                "R"),
            "\"got-abc\"-0");
}

TEST_F(StreamsTest, CryptAsGlibc) {
  // A partial list gives the method ("$1$": MD5-crypt) and gets a random salt.
  std::string h =
      Val("atom_codes('$1$', P), append(P, _, E), crypt(secret, E), atom_codes(A, E)", "A");
  ASSERT_EQ(h.rfind("'$1$", 0), 0u) << h;
  EXPECT_GT(h.size(), 20u);
  std::string hash = h.substr(1, h.size() - 2);
  EXPECT_EQ(Val("atom_codes('" + hash + "', E), (crypt(secret, E) -> R = yes ; R = no)", "R"),
            "yes");
  EXPECT_EQ(Val("atom_codes('" + hash + "', E), (crypt(other, E) -> R = yes ; R = no)", "R"), "no");
  EXPECT_EQ(Val("crypt(secret, E), E = [_|_], R = ok", "R"), "ok");
}

TEST_F(StreamsTest, LibraryAssoc) {
  EXPECT_EQ(Val("numlist(1, 200, Ns), findall(K-v(K), (member(N, Ns), K is (N * 37) mod 211), Ps), "
                "list_to_assoc(Ps, A), get_assoc(74, A, V), put_assoc(74, A, new, A2), "
                "get_assoc(74, A2, V2), assoc_to_keys(A2, Ks), length(Ks, Len), msort(Ks, Ks), "
                "max_assoc(A2, Max, _), min_assoc(A2, Min, _), "
                "(get_assoc(0, A, _) -> In = yes ; In = no), R = [V, V2, Len, Max, Min, In]",
                "R"),
            "[v(74),new,200,210,1,no]");
  EXPECT_EQ(Val("empty_assoc(E), put_assoc(b, E, 2, A1), put_assoc(a, A1, 1, A2), "
                "assoc_to_list(A2, L), assoc_to_values(A2, Vs), R = L/Vs",
                "R"),
            "[a-1,b-2]/[1,2]");
  EXPECT_EQ(Val("catch(list_to_assoc([a-1, a-2], _), error(E, _), true)", "E"),
            "domain_error(unique_key_pairs,[a-1,a-2])");
  EXPECT_EQ(Val("catch(get_assoc(a, notassoc, _), error(E, _), true)", "E"),
            "type_error(assoc,notassoc)");
  // Balanced: 1023 keys inserted in order give a tree of depth 10.
  Load(
      "depth(t, 0).\n"
      "depth(t(_, _, _, L, R), D) :- depth(L, DL), depth(R, DR), D is max(DL, DR) + 1.\n");
  EXPECT_EQ(Val("empty_assoc(E), numlist(1, 1023, Ns), "
                "foldl([K, A0, A1]>>put_assoc(K, A0, K, A1), Ns, E, A), depth(A, D)",
                "D"),
            "10");
}

TEST_F(StreamsTest, DcgRulesAndPhrase) {
  Load(
      "greeting --> [hello], name.\n"
      "name --> [world].\n"
      "name --> [prolog].\n"
      "digits([D|T]) --> digit(D), digits(T).\n"
      "digits([D]) --> digit(D).\n"
      "digit(D) --> [D], { code_type(D, digit) }.\n"
      "ab --> \"a\", !, ab.\n"
      "ab --> [].\n"
      "look, [X] --> [X].\n");
  EXPECT_EQ(Once("phrase(greeting, [hello, world])"), "true");
  EXPECT_EQ(Once("phrase(greeting, [hello, there])"), "false");
  EXPECT_EQ(Val("findall(N, phrase(greeting, [hello, N]), Ns)", "Ns"), "[world,prolog]");
  EXPECT_EQ(Val("atom_codes('123x', Cs), phrase(digits(Ds), Cs, Rest), atom_codes(A, Ds), "
                "atom_codes(R0, Rest), R = A/R0",
                "R"),
            "'123'/x");
  EXPECT_EQ(Val("atom_codes(aaab, Cs), phrase(ab, Cs, Rest), atom_codes(R, Rest)", "R"), "b");
  EXPECT_EQ(Val("phrase(look, [q, r], Rest)", "Rest"), "[q,r]");
  EXPECT_EQ(Val("catch(phrase(_, []), error(E, _), true)", "E"), "instantiation_error");
  EXPECT_EQ(Val("dcg_translate_rule((a --> [x], b), C), C = (a(S0, S) :- (S0 = [x|M], b(M1, S1))), "
                "M == M1, S == S1, R = ok",
                "R"),
            "ok");
}

TEST_F(StreamsTest, FramesNameTheCaller) {
  Load(
      "outer(R) :- middle(k, R), is_list(R).\n"
      "middle(K, X) :- prolog_current_frame(F), prolog_frame_attribute(F, parent, P),\n"
      "    prolog_frame_attribute(P, goal, G), prolog_frame_attribute(F, goal, Me),\n"
      "    prolog_frame_attribute(P, predicate_indicator, PI), functor(G, GN, GA),\n"
      "    arg(1, Me, MeK), X = [GN/GA, MeK, PI, K].\n"
      "% KnowRob's has_to_work/2 reads its caller's goal the same way.\n"
      "caller(A) :- check(A), atom(A).\n"
      "check(A) :- prolog_current_frame(F), prolog_frame_attribute(F, parent, P),\n"
      "    prolog_frame_attribute(P, goal, G), functor(G, N, Ar),\n"
      "    throw(error(failure_error(A), context(N/Ar, _))).\n");
  EXPECT_EQ(Val("outer(X)", "X"), "[outer/1,k,user:outer/1,k]");
  EXPECT_EQ(Val("catch(caller(1), error(_, context(C, _)), true)", "C"), "caller/1");
  EXPECT_EQ(Val("catch(prolog_frame_attribute(999, goal, _), error(E, _), true)", "E"),
            "existence_error(frame,999)");
}

// A one-connection HTTP server on 127.0.0.1 (a free port) answering `reply`.
class OneShotHttp {
 public:
  explicit OneShotHttp(std::string reply) : reply_(std::move(reply)) {
    fd_ = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
    socklen_t len = sizeof a;
    getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    listen(fd_, 4);
    thread_ = std::thread([this] {
      int c = accept(fd_, nullptr, nullptr);
      if (c < 0) return;
      char buf[4096];
      std::string req;
      while (req.find("\r\n\r\n") == std::string::npos) {
        ssize_t n = read(c, buf, sizeof buf);
        if (n <= 0) break;
        req.append(buf, static_cast<size_t>(n));
      }
      request_ = req;
      (void)!write(c, reply_.data(), reply_.size());
      close(c);
    });
  }
  ~OneShotHttp() {
    shutdown(fd_, SHUT_RDWR);
    close(fd_);
    thread_.join();
  }
  int port() const { return port_; }
  std::string request() const { return request_; }

 private:
  std::string reply_;
  int fd_ = -1;
  int port_ = 0;
  std::thread thread_;
  std::string request_;
};

TEST_F(StreamsTest, HttpOpenReadsABody) {
  {
    OneShotHttp srv(
        "HTTP/1.1 200 OK\r\nContent-Type: text/plain\r\nContent-Length: 17\r\n"
        "Connection: close\r\n\r\nfirst line\nf(x).\n");
    std::string url = "http://127.0.0.1:" + std::to_string(srv.port()) + "/maps/a.owl";
    EXPECT_EQ(Val("http_open('" + url +
                      "', S, [status_code(C)]), read_line_to_string(S, L), read(S, T), "
                      "read(S, E), close(S), R = [C, L, T, E]",
                  "R"),
              "[200,\"first line\",f(x),end_of_file]");
    EXPECT_EQ(srv.request().rfind("GET /maps/a.owl HTTP/1.1\r\n", 0), 0u) << srv.request();
  }
  {
    OneShotHttp srv("HTTP/1.1 404 Not Found\r\nContent-Length: 0\r\nConnection: close\r\n\r\n");
    std::string url = "http://127.0.0.1:" + std::to_string(srv.port()) + "/none";
    EXPECT_EQ(
        Val("catch(http_open('" + url + "', _, []), error(E, context(_, W)), true), R = E/W", "R"),
        "existence_error(url,'" + url + "')/status(404,'Not Found')");
  }
  EXPECT_EQ(Val("catch(http_open('https://example.org/', _, []), error(E, _), true)", "E"),
            "domain_error(http_url,'https://example.org/')");
}

}  // namespace
}  // namespace somkb::engine::testing
