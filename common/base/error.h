// The two error channels (after pbrt): InputError for bad input, reported with where it is;
// CA_CHECK for bugs, printing the values that broke the invariant.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace ca {

// Where in an input something is: "scene.json:12" or "room.obj:340" or "scene.json".
struct FileLoc {
  std::string file;
  int line = 0;  // 0: the whole file, no line known

  std::string str() const { return line > 0 ? file + ":" + std::to_string(line) : file; }
};

// Bad input: the user can fix it. what() is "file:line: message", ready to print.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
  InputError(const FileLoc& loc, const std::string& message)
      : std::runtime_error(loc.str() + ": " + message), loc_(loc) {}
  const FileLoc& loc() const { return loc_; }

 private:
  FileLoc loc_;
};

// A broken invariant inside the program.
class InternalError : public std::logic_error {
 public:
  explicit InternalError(const std::string& message) : std::logic_error(message) {}
};

namespace detail {
[[noreturn]] void check_failed(const char* file, int line, const std::string& what);

template <class A, class B>
[[noreturn]] void check_op_failed(const char* file, int line, const char* expr, const A& a,
                                  const B& b) {
  std::ostringstream s;
  s << expr << " with " << a << " vs " << b;
  check_failed(file, line, s.str());
}
}  // namespace detail

}  // namespace ca

#define CA_CHECK(cond)                                                  \
  do {                                                                  \
    if (!(cond)) ::ca::detail::check_failed(__FILE__, __LINE__, #cond); \
  } while (false)

#define CA_CHECK_OP(a, op, b)                                                           \
  do {                                                                                  \
    const auto& ca_check_a_ = (a);                                                      \
    const auto& ca_check_b_ = (b);                                                      \
    if (!(ca_check_a_ op ca_check_b_))                                                  \
      ::ca::detail::check_op_failed(__FILE__, __LINE__, #a " " #op " " #b, ca_check_a_, \
                                    ca_check_b_);                                       \
  } while (false)

#define CA_CHECK_EQ(a, b) CA_CHECK_OP(a, ==, b)
#define CA_CHECK_NE(a, b) CA_CHECK_OP(a, !=, b)
#define CA_CHECK_LT(a, b) CA_CHECK_OP(a, <, b)
#define CA_CHECK_LE(a, b) CA_CHECK_OP(a, <=, b)
#define CA_CHECK_GT(a, b) CA_CHECK_OP(a, >, b)
#define CA_CHECK_GE(a, b) CA_CHECK_OP(a, >=, b)
