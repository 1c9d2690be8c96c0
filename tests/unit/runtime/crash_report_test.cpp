#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "usvt/runtime/crash_report.hpp"

namespace {

struct ChildEnd {
  int wait_status = 0;
  std::string stderr_text;
};

// Runs `fault` in a forked child whose stderr is a pipe; returns the child's wait status and what it wrote.
template <typename Fault>
ChildEnd run_faulting_child(Fault fault) {
  int fds[2];
  REQUIRE(::pipe(fds) == 0);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::close(fds[0]);
    ::dup2(fds[1], STDERR_FILENO);
    usvt::runtime::install_crash_report("usvt-crash-test");
    fault();
    ::_exit(0);
  }
  ::close(fds[1]);
  ChildEnd end;
  char buffer[4096];
  for (ssize_t n; (n = ::read(fds[0], buffer, sizeof(buffer))) > 0;)
    end.stderr_text.append(buffer, static_cast<std::size_t>(n));
  ::close(fds[0]);
  REQUIRE(::waitpid(pid, &end.wait_status, 0) == pid);
  return end;
}

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
constexpr bool kSanitizer = true;
#else
constexpr bool kSanitizer = false;
#endif
#else
constexpr bool kSanitizer = false;
#endif

}  // namespace

TEST_CASE("a segmentation fault is reported with its address and call stack, then kills as before",
          "[runtime][crash]") {
  if (kSanitizer) {
    WARN("skipped: the sanitizer's own SIGSEGV report replaces this one");
    return;
  }
  const ChildEnd end = run_faulting_child([] {
    volatile std::uintptr_t address = 16;
    *reinterpret_cast<volatile int*>(address) = 1;
  });
  REQUIRE(WIFSIGNALED(end.wait_status));
  CHECK(WTERMSIG(end.wait_status) == SIGSEGV);
  CHECK(end.stderr_text.find("usvt-crash-test: fatal SIGSEGV at address 0x10;") == 0);
  // At least two frames after the header line (the handler and the faulting function).
  std::size_t lines = 0;
  for (const char c : end.stderr_text)
    lines += c == '\n' ? 1 : 0;
  CHECK(lines >= 3);
}

TEST_CASE("an abort is reported without an address and still ends the process with SIGABRT",
          "[runtime][crash]") {
  if (kSanitizer) {
    WARN("skipped: the sanitizer's own handlers may replace this one");
    return;
  }
  const ChildEnd end = run_faulting_child([] { std::abort(); });
  REQUIRE(WIFSIGNALED(end.wait_status));
  CHECK(WTERMSIG(end.wait_status) == SIGABRT);
  CHECK(end.stderr_text.rfind("usvt-crash-test: fatal SIGABRT; call stack", 0) == 0);
}
