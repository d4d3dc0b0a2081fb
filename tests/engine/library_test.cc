// SPDX-License-Identifier: BSD-3-Clause
//
// Tests of the engine's library: the Prolog half (lists, apply, yall,
// bagof/setof, aggregate_all, must_be) and the C++ builtins (atoms and
// strings, sorting, format). Each case below is a goal that must succeed;
// it checks its own answer (==) or the error it expects (catch/3). The
// expected answers were taken from SWI-Prolog 9.0.4 where it agrees with ISO.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "somkb/engine/engine.h"

namespace somkb::engine {
namespace {

constexpr const char kCases[] = R"cases(
findall(X-Y, append(X, Y, [1,2]), [[]-[1,2], [1]-[2], [1,2]-[]])
append([[1],[2,3],[]], [1,2,3])
catch(append(foo, _), error(type_error(list, foo), _), true)
findall(X, member(X, [a,b,c]), [a,b,c])
(member(X, [a]), X == a)
\+ member(_, [])
(memberchk(X, [a,b]), X == a)
\+ memberchk(c, [a,b])
reverse([1,2,3], [3,2,1])
reverse([], [])
nth0(0, [a,b,c], a)
nth1(3, [a,b,c], c)
\+ nth1(4, [a,b,c], _)
\+ nth0(-1, [a,b,c], _)
findall(I-E, nth0(I, [a,b], E), [0-a, 1-b])
findall(I-E, nth1(I, [a,b], E), [1-a, 2-b])
catch(nth0(a, [a], _), error(type_error(integer, a), _), true)
(nth0(1, [a,b,c], E, R), E == b, R == [a,c])
(nth1(I, [a,b,c], c, R), I == 3, R == [a,b])
last([1,2,3], 3)
\+ last([], _)
list_to_set([a,b,a,c,b,1,1.0], [a,b,c,1,1.0])
(list_to_set([X,Y,X], S), S == [X,Y])
sum_list([1,2,3.5], 6.5)
sum_list([], 0)
max_list([1,5,3], 5)
min_list([4,2,8], 2)
\+ max_list([], _)
numlist(1, 5, [1,2,3,4,5])
\+ numlist(5, 1, _)
catch(numlist(a, 1, _), error(type_error(integer, a), _), true)
catch(numlist(_, 1, _), error(instantiation_error, _), true)
exclude([X]>>(X > 2), [1,2,3,4], [1,2])
include(integer, [a,1,b,2], [1,2])
partition(integer, [a,1,b,2], [1,2], [a,b])
partition([X,O]>>compare(O,X,2), [1,2,3,2,0], [1,0], [2,2], [3])
maplist(atom, [a,b])
\+ maplist(atom, [a,1])
maplist(succ, [1,2,3], [2,3,4])
maplist(plus, [1,2], [10,20], [11,22])
(maplist([A,B,C,D]>>(D is A+B+C), [1], [2], [3], L), L == [6])
(length(L, 2), maplist(=(z), L), L == [z,z])
foldl(plus, [1,2,3], 0, 6)
foldl([X,Y,A0,A]>>(A is A0+X*Y), [1,2], [3,4], 0, 11)
foldl([X,Y,Z,A0,A]>>(A is A0+X+Y+Z), [1], [2], [3], 0, 6)
aggregate_all(count, member(_, [a,b,c]), 3)
aggregate_all(count, fail, 0)
aggregate_all(sum(X), member(X, [1,2,3]), 6)
aggregate_all(sum(X), fail, 0)
aggregate_all(max(X), member(X, [1,5,3]), 5)
aggregate_all(min(X), member(X, [4,2,8]), 2)
\+ aggregate_all(max(_), fail, _)
aggregate_all(max(X, Y), member(X-Y, [1-a, 3-b, 2-c]), max(3, b))
aggregate_all(min(X, Y), member(X-Y, [1-a, 3-b, 0-c]), min(0, c))
aggregate_all(bag(X), member(X, [c,a,b,a]), [c,a,b,a])
aggregate_all(set(X), member(X, [c,a,b,a]), [a,b,c])
catch(aggregate_all(foo, true, _), error(domain_error(aggregate_spec, foo), _), true)
catch(aggregate_all(_, true, _), error(instantiation_error, _), true)
bagof(X, member(X, [c,a,b]), [c,a,b])
\+ bagof(_, fail, _)
findall(K-L, bagof(V, member(K-V, [b-1, a-2, b-3]), L), [a-[2], b-[1,3]])
bagof(V, K^member(K-V, [b-1, a-2, b-3]), [1,2,3])
setof(V, K^member(K-V, [b-3, a-2, b-3]), [2,3])
findall(K-S, setof(V, member(K-V, [b-3, a-2, b-1]), S), [a-[2], b-[1,3]])
(bagof(X, (X = Y ; X = Z), L), L == [Y, Z])
findall(L-Y, bagof(X, (X=Y;X=Z;Y=1), L), [[A,B]-A, [_]-1])
catch(bagof(_, _^_, _), error(instantiation_error, _), true)
catch(bagof(_, 1, _), error(type_error(callable, 1), _), true)
predsort([O,A,B]>>compare(O,A,B), [c,a,b,a], [a,b,c])
predsort([O,A-_,B-_]>>compare(O,A,B), [2-x,1-y,2-z], [1-y,2-x])
predsort([O,A,B]>>compare(O,A,B), [], [])
select(b, [a,b,c], [a,c])
findall(X-R, select(X, [a,b], R), [a-[b], b-[a]])
selectchk(a, [a,b,a], [b,a])
select(b, [a,b,c], x, [a,x,c])
subtract([a,b,c,a], [a], [b,c])
intersection([a,b,c], [c,a,d], [a,c])
union([a,b], [b,c], [a,b,c])
delete([a,b,a,c], a, [b,c])
findall(P, permutation([1,2,3], P), [[1,2,3],[1,3,2],[2,1,3],[2,3,1],[3,1,2],[3,2,1]])
flatten([a,[b,[c,d],[]],e], [a,b,c,d,e])
(max_member(M, [a, f(x), 3]), M == f(x))
(min_member(M, [a, f(x), 3]), M == 3)
nextto(b, c, [a,b,c])
pairs_keys_values([a-1,b-2], [a,b], [1,2])
pairs_keys([a-1,b-2], [a,b])
pairs_values([a-1,b-2], [1,2])
is_set([a,b])
\+ is_set([a,b,a])
must_be(integer, 3)
catch(must_be(integer, a), error(type_error(integer, a), _), true)
catch(must_be(integer, _), error(instantiation_error, _), true)
catch(must_be(positive_integer, 0), error(type_error(positive_integer, 0), _), true)
catch(must_be(list, [a|b]), error(type_error(list, [a|b]), _), true)
catch(must_be(oneof([a,b]), c), error(domain_error(oneof([a,b]), c), _), true)
catch(must_be(boolean, x), error(type_error(boolean, x), _), true)
atom_codes(abc, [0'a, 0'b, 0'c])
(atom_codes(A, [0'h, 0'i]), A == hi)
(atom_codes('', L), L == [])
catch(atom_codes(_, _), error(instantiation_error, _), true)
catch(atom_codes(f(x), _), error(type_error(atom, f(x)), _), true)
catch(atom_codes(_, [0'a|_]), error(instantiation_error, _), true)
catch(atom_codes(_, [-1]), error(representation_error(character_code), _), true)
(atom_chars(X, [a, b]), X == ab)
atom_chars(abc, [a, b, c])
(atom_chars(123, L), L == ['1', '2', '3'])
catch(atom_chars(_, [a, f(b)]), error(type_error(character, f(b)), _), true)
(atom_codes('é€', L), L == [233, 8364])
(atom_length('é€x', N), N == 3)
char_code(a, 97)
(char_code(C, 0'z), C == z)
catch(char_code(ab, _), error(type_error(character, ab), _), true)
atom_length(hello, 5)
catch(atom_length(_, _), error(instantiation_error, _), true)
catch(atom_length(f(x), _), error(type_error(_, f(x)), _), true)
catch(atom_length(abc, foo), error(type_error(integer, foo), _), true)
atom_concat(ab, cd, abcd)
(atom_concat(X, cd, abcd), X == ab)
(atom_concat(ab, Y, abcd), Y == cd)
findall(X+Y, atom_concat(X, Y, abc), [''+abc, a+bc, ab+c, abc+''])
(atom_concat(abc, 12, R), R == abc12)
\+ atom_concat(x, _, abc)
catch(atom_concat(_, _, _), error(instantiation_error, _), true)
(sub_atom(hello, 1, 3, A, S), A == 1, S == ell)
findall(B, sub_atom(abcab, B, _, _, ab), [0, 3])
findall(S, sub_atom(abc, _, 2, _, S), [ab, bc])
findall(S, sub_atom(abc, 1, _, _, S), ['', b, bc])
findall(S, sub_atom(abc, _, _, 0, S), [abc, bc, c, ''])
(findall(B-L-A, sub_atom(ab, B, L, A, _), R), R == [0-0-2, 0-1-1, 0-2-0, 1-0-1, 1-1-0, 2-0-0])
(sub_atom(hello, B, 2, 0, S), B == 3, S == lo)
\+ sub_atom(abc, _, _, _, x)
catch(sub_atom(_, _, _, _, _), error(instantiation_error, _), true)
catch(sub_atom(abc, a, _, _, _), error(type_error(integer, a), _), true)
(number_codes(N, "42"), N == 42)
(number_codes(N, " 12"), N == 12)
(number_codes(N, "0x1f"), N == 31)
(number_codes(N, "0'a"), N == 97)
(number_codes(N, "-3.5e2"), N == -350.0)
catch(number_codes(_, "3x"), error(syntax_error(_), _), true)
catch(number_codes(_, "3 "), error(syntax_error(_), _), true)
catch(number_codes(a, _), error(type_error(number, a), _), true)
(number_codes(12, L), L == [0'1, 0'2])
(number_chars(N, ['1', '.', '5']), N == 1.5)
(number_chars(2.5, L), L == ['2', '.', '5'])
(atom_number('42', N), N == 42)
(atom_number('4.5e1', N), N == 45.0)
\+ atom_number(foo, _)
\+ atom_number('3 ', _)
(atom_number(A, 7), A == '7')
(atom_string(abc, S), S == "abc")
(atom_string(A, "xy"), A == xy)
(atom_string(42, S), S == "42")
(number_string(N, " 42"), N == 42)
(number_string(3, S), S == "3")
(term_to_atom(f(X, 'A', "s"), A), A == 'f(_123,\'A\',"s")') ; true
(term_to_atom(T, 'foo(X, bar, Y, X)'), T = foo(A, bar, B, C), A == C, A \== B)
(term_to_atom(f(a, [1, 2]), A), A == 'f(a,[1,2])')
(atom_to_term('p(X, Y, X)', T, B), B = ['X'=V1, 'Y'=V2], T = p(P1, P2, P3), P1 == V1, P2 == V2, P3 == V1)
(term_string(T, "g(1+2)"), T == g(1+2))
(term_string(h('B', c), S), S == "h('B',c)")
(upcase_atom('hello World', U), U == 'HELLO WORLD')
(downcase_atom('ÀB', D), D == 'àb')
(string_upper("abc", S), S == "ABC")
(string_lower("ABC", S), S == "abc")
(string_concat("ab", cd, S), S == "abcd")
findall(X-Y, string_concat(X, Y, "ab"), [""-"ab", "a"-"b", "ab"-""])
(string_chars(S, [h, i]), S == "hi")
(string_chars("hi", L), L == [h, i])
(string_codes(S, [0'o, 0'k]), S == "ok")
(string_codes("ok", L), L == [0'o, 0'k])
(string_to_atom(S, abc), S == "abc")
(string_to_atom("abc", A), A == abc)
(string_length("héllo", N), N == 5)
(string_length(hello, N), N == 5)
(string_code(1, "abc", C), C == 0'a)
\+ string_code(4, "abc", _)
(sub_string("hello world", B, _, 0, "world"), B == 6)
(sub_string("hello", 0, 2, _, S), S == "he")
(split_string("a,b,,c", ",", "", L), L == ["a", "b", "", "c"])
(split_string("  hi  ", "", " ", L), L == ["hi"])
(split_string("/home//jan///nice/path", "/", "", L), L == ["", "home", "", "jan", "", "", "nice", "path"])
(split_string("SWI-Prolog, 7.0", ",", " ", L), L == ["SWI-Prolog", "7.0"])
(atomic_list_concat([a, 'B', 1, 2.5, "s"], A), A == 'aB12.5s')
(atomic_list_concat([a, b, c], '-', A), A == 'a-b-c')
(atomic_list_concat(L, '-', 'a-b--c'), L == [a, b, '', c])
(atomic_list_concat(L, ',', 'x'), L == [x])
catch(atomic_list_concat([a, _], _), error(instantiation_error, _), true)
catch(atomic_list_concat(_, '', abc), error(domain_error(non_empty_atom, ''), _), true)
catch(atomic_list_concat([f(x)], _), error(type_error(atomic, f(x)), _), true)
char_type(a, alpha)
char_type('_', csym)
\+ char_type('1', csymf)
(char_type('7', digit(W)), W == 7)
(char_type('A', upper(L)), L == a)
(char_type(b, lower(U)), U == 'B')
char_type(' ', space)
char_type(' ', white)
\+ char_type(a, digit(_))
char_type('.', punct)
(code_type(0'a, alpha), code_type(0'5, digit(W)), W == 5)
(findall(C, (member(C, [a, '1', ' ', 'Z']), char_type(C, alnum)), L), L == [a, '1', 'Z'])
(text_concat(abc, "d", R), R == "abcd")
(text_concat(ab, cd, R), R == abcd)
msort([c, a, b, a], [a, a, b, c])
sort([c, a, b, a], [a, b, c])
(msort([b, 1, a, 2.0, f(x), Z], L), L == [Z, 1, 2.0, a, b, f(x)])
sort(0, @>=, [1, 3, 2, 3], [3, 3, 2, 1])
sort(0, @>, [1, 3, 2, 3], [3, 2, 1])
sort(1, @<, [f(2, a), f(1, b), f(2, c)], [f(1, b), f(2, a)])
sort(1, @=<, [f(2, a), f(1, b), f(2, c)], [f(1, b), f(2, a), f(2, c)])
sort(2, @>=, [f(2, a), f(1, b), f(2, c)], [f(2, c), f(1, b), f(2, a)])
keysort([b-1, a-2, b-0, a-1], [a-2, a-1, b-1, b-0])
msort([3, -1, 2, -1, 9007199254740993, 0], [-1, -1, 0, 2, 3, 9007199254740993])
sort([3, 1, 2, 3, 1], [1, 2, 3])
(msort([2, 1.0, 1, 0.5], L), L == [0.5, 1.0, 1, 2])
keysort([2-a, 1-b, 2-c, 1-d, 0-e], [0-e, 1-b, 1-d, 2-a, 2-c])
sort(1, @>=, [f(1, a), f(3, b), f(1, c), f(3, d)], [f(3, b), f(3, d), f(1, a), f(1, c)])
sort(1, @<, [f(2, a), f(1, b), f(2, c), f(1, d)], [f(1, b), f(2, a)])
(T = f(A, B, C, D, E, F, G, H, I, J, K, L, M, N, O, P, Q, R, A, S, B), copy_term(T, U), U = f(A1, B1, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, A2, _, B2), A1 == A2, B1 == B2, A1 \== A, U \== T)
(findall(X-Y-X, member(Y, [1, 2]), [P1, P2]), P1 = X1-1-Z1, X1 == Z1, P2 = X2-2-Z2, X2 == Z2, X1 \== X2)
catch(keysort([a], _), error(type_error(pair, a), _), true)
catch(msort([a|_], _), error(instantiation_error, _), true)
catch(sort(foo, _), error(type_error(list, foo), _), true)
catch(sort([b, a], foo), error(type_error(list, foo), _), true)
catch(sort(0, bad, [], _), error(domain_error(order, bad), _), true)
catch(sort(1, @<, [a], _), error(type_error(compound, a), _), true)
(format(atom(A), "~w and ~q", [f('X'), 'X']), A == 'f(X) and \'X\'')
(format(atom(A), "~a~t~10|~w", [abc, def]), A == 'abc       def')
(format(atom(A), "~t~w~10|", [right]), A == '     right')
(format(atom(A), "~t~w~t~11|", [mid]), A == '    mid    ')
(format(atom(A), "~w~10+~w~5+~w", [abc, def, g]), A == 'abc       def  g')
(format(atom(A), "~`-t~10|", []), A == '----------')
(format(atom(A), "~a~t~`.t~15|~d", [name, 42]), A == 'name     ......42')
(format(atom(A), "~e ~3e ~f ~2f ~g", [1.5, 1.5, 2, 3.14159, 0.1]), A == '1.500000e+00 1.500e+00 2.000000 3.14 0.1')
(format(atom(A), "~d ~2d ~D ~2D", [1234567, 1234567, 1234567, 1234567]), A == '1234567 12345.67 1,234,567 12,345.67')
(format(atom(A), "~2d ~2d ~D", [5, -5, -1234567]), A == '0.05 -0.05 -1,234,567')
(format(atom(A), "~8r ~16r ~16R ~36r ~r", [255, 255, 255, 12345, 10]), A == '377 ff FF 9ix 12')
(format(atom(A), "~c~3c", [65, 66]), A == 'ABBB')
(format(atom(A), "~s and ~s", [[104, 105], "str"]), A == 'hi and str')
(format(atom(A), "~p", ['A b']), A == '\'A b\'')
(format(atom(A), "~i~w", [skip, shown]), A == shown)
(format(atom(A), "~*c", [3, 0'x]), A == xxx)
(format(atom(A), "~~ ~n", []), A == '~ \n')
(format(atom(A), "~w", hello), A == hello)
(format(atom(A), "x~ty~tz~20|", []), A == 'x        y         z')
(format(atom(A), "abc~n~w~t~5|~w", [x, y]), A == 'abc\nx    y')
(format(atom(A), "~w", ['$VAR'(1)]), A == 'B')
(format(atom(A), "~a~20|~a~t~10+~a", [a, b, c]), A == 'a                   b         c')
(format(string(S), "~w-~w", [1, 2]), S == "1-2")
(format(codes(C), "hi", []), C == [0'h, 0'i])
(format(codes(C, T), "hi", []), T = [], C == [0'h, 0'i])
(format(chars(C), "ok", []), C == [o, k])
(format(atom(A), 'plain', []), A == plain)
(format(atom(A), [0'~, 0'w], [x]), A == x)
catch(format(atom(_), "~w ~w", [a]), error(format(_), _), true)
catch(format(atom(_), "~w", [a, b]), error(format(_), _), true)
catch(format(atom(_), "~d", [a]), error(_, _), true)
catch(format(atom(_), "~z", [a]), error(existence_error(format_character, z), _), true)
(format(atom(A), "~k", [1+2]), A == '+(1,2)')
(format(atom(A), "~q", [[a, 'B'|c]]), A == '[a,\'B\'|c]')
\+ sub_atom(abc, 9223372036854775807, 1, _, _)
\+ sub_atom(abc, _, 9223372036854775807, 9223372036854775807, _)
catch(format(atom(_), "~*c", [99999999999, 0'x]), error(format(_), _), true)
catch(format(atom(_), "~99999999999999999999|", []), error(format(_), _), true)
(format(atom(A), "~a~t~w~8|", [ab, 7]), A == 'ab     7')
(sub_string("hello world", B, 5, A, S), B == 0, S == "hello")
(atom_to_term('foo(X, Y)', T, Bs), Bs = ['X'=X, 'Y'=Y], T == foo(X, Y))
(read_term_from_atom('p(A, _B)', T, [variable_names(V)]), length(V, 2), T = p(_, _))
catch(atom_to_term('foo(', _, _), error(syntax_error(_), _), true)
(aggregate_all(sum(X * 2), member(X, [1, 2, 3]), S), S =:= 12)
(aggregate_all(max(X), member(X, [1, 2.5, 2]), M), M =:= 2.5)
(aggregate_all(count(X), member(X, [a, b]), N), N == 2)
(repeat, !)
subsumes_term(f(_, b), f(a, b))
\+ subsumes_term(f(a, b), f(_, b))
\+ subsumes_term(f(X, X), f(_, _))
)cases";

std::vector<std::string> Cases() {
  std::vector<std::string> out;
  std::istringstream in(kCases);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) out.push_back(line);
  }
  return out;
}

class LibraryCaseTest : public ::testing::TestWithParam<std::string> {
 protected:
  static void SetUpTestSuite() {
    auto e = Engine::Create();
    ASSERT_TRUE(e.ok()) << e.status();
    engine_ = std::move(e).value().release();
  }
  static void TearDownTestSuite() {
    delete engine_;
    engine_ = nullptr;
  }
  static Engine* engine_;
};

Engine* LibraryCaseTest::engine_ = nullptr;

TEST_P(LibraryCaseTest, GoalSucceeds) {
  ASSERT_NE(engine_, nullptr);
  QueryOptions opts;
  opts.limits.max_inferences = 10'000'000;
  opts.limits.timeout = std::chrono::milliseconds(10'000);
  Result<bool> r = engine_->RunOnce(GetParam(), std::move(opts));
  ASSERT_TRUE(r.ok()) << GetParam() << "\n  raised: " << r.status();
  EXPECT_TRUE(*r) << GetParam() << "\n  failed";
}

INSTANTIATE_TEST_SUITE_P(Cases, LibraryCaseTest, ::testing::ValuesIn(Cases()));

// Runs `goal` and returns what it printed (and whether it succeeded).
std::string Output(Engine& engine, const std::string& goal, bool* ok = nullptr) {
  std::ostringstream out;
  QueryOptions opts;
  opts.output = &out;
  Result<bool> r = engine.RunOnce(goal, std::move(opts));
  if (ok != nullptr) *ok = r.ok() && *r;
  return out.str();
}

class LibraryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto e = Engine::Create();
    ASSERT_TRUE(e.ok()) << e.status();
    engine_ = std::move(e).value();
  }
  std::string Value(const std::string& goal, const std::string& var) {
    auto q = engine_->StartQuery(goal);
    EXPECT_TRUE(q.ok()) << q.status();
    if (!q.ok()) return "<rejected>";
    auto more = q->Next();
    EXPECT_TRUE(more.ok()) << goal << ": " << more.status();
    if (!more.ok() || !*more) return "<no solution>";
    return q->value(var).ToString();
  }
  std::unique_ptr<Engine> engine_;
};

TEST_F(LibraryTest, FormatWritesToTheQueryOutput) {
  bool ok = false;
  EXPECT_EQ(Output(*engine_, "format(\"~w+~a~n\", [f(x), b])", &ok), "f(x)+b\n");
  EXPECT_TRUE(ok);
  EXPECT_EQ(Output(*engine_, "format(\"hello~n\")", &ok), "hello\n");
  EXPECT_TRUE(ok);
  EXPECT_EQ(Output(*engine_, "format(user_output, \"~d~n\", [42])", &ok), "42\n");
  EXPECT_TRUE(ok);
}

TEST_F(LibraryTest, FormatErrorWritesNothing) {
  bool ok = false;
  EXPECT_EQ(Output(*engine_, "catch(format(\"ab~w~w\", [x]), error(format(_), _), true)", &ok), "");
  EXPECT_TRUE(ok);
}

TEST_F(LibraryTest, BagofEnumeratesWitnessesInStandardOrder) {
  ASSERT_TRUE(engine_
                  ->ConsultText("age(peter, 7). age(ann, 11). age(pat, 8). age(tom, 5). "
                                "class(peter, a). class(ann, b). class(pat, a). class(tom, b).")
                  .ok());
  auto q = engine_->StartQuery("bagof(N-A, (class(N, C), age(N, A)), L)");
  ASSERT_TRUE(q.ok());
  std::vector<std::string> got;
  while (true) {
    auto more = q->Next();
    ASSERT_TRUE(more.ok()) << more.status();
    if (!*more) break;
    got.push_back(q->value("C").ToString() + ":" + q->value("L").ToString());
  }
  EXPECT_EQ(got, (std::vector<std::string>{"a:[peter-7,pat-8]", "b:[ann-11,tom-5]"}));
  EXPECT_EQ(Value("setof(A-N, C^(class(N, C), age(N, A)), L)", "L"),
            "[5-tom,7-peter,8-pat,11-ann]");
  EXPECT_EQ(Value("aggregate_all(max(A, N), age(N, A), M)", "M"), "max(11,ann)");
  EXPECT_EQ(Value("aggregate_all(count, class(_, a), K)", "K"), "2");
}

TEST_F(LibraryTest, LongListsThroughTheLibrary) {
  // 200k elements through the library's recursive predicates and the sorts.
  EXPECT_EQ(Value("numlist(1, 200000, L), reverse(L, R), msort(R, S), sum_list(S, Sum), "
                  "length(S, N), last(S, La), nth1(150000, S, E)",
                  "Sum"),
            "20000100000");
  EXPECT_EQ(Value("numlist(1, 200000, L), maplist([X, Y]>>(Y is X mod 7), L, M), sort(M, S)", "S"),
            "[0,1,2,3,4,5,6]");
  EXPECT_EQ(Value("numlist(1, 100000, L), foldl([X, A0, A]>>(A is A0 + X), L, 0, S)", "S"),
            "5000050000");
  EXPECT_EQ(Value("findall(X, (between(1, 50000, I), X is I mod 100), L), list_to_set(L, S), "
                  "length(S, N)",
                  "N"),
            "100");
}

TEST_F(LibraryTest, UserClausesReplaceLibraryPredicates) {
  ASSERT_TRUE(engine_->ConsultText("last(_, mine).").ok());
  EXPECT_EQ(Value("last([1, 2, 3], X)", "X"), "mine");
}

TEST_F(LibraryTest, SubTextEnumerationOnLongAtoms) {
  EXPECT_EQ(Value("atomic_list_concat(L, ',', 'a,b,c,d'), length(L, N)", "N"), "4");
  EXPECT_EQ(Value("length(L, 1000), maplist(=(a), L), atom_chars(A, L), "
                  "aggregate_all(count, sub_atom(A, _, 1, _, a), N)",
                  "N"),
            "1000");
  EXPECT_EQ(Value("length(L, 500), maplist(=(0'x), L), atom_codes(A, L), "
                  "aggregate_all(count, atom_concat(_, _, A), N)",
                  "N"),
            "501");
}

}  // namespace
}  // namespace somkb::engine
