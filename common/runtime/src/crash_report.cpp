#include "usvt/runtime/crash_report.hpp"

#include <signal.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <mutex>

#if defined(__has_include)
#if __has_include(<execinfo.h>)
#include <execinfo.h>
#define USVT_HAVE_BACKTRACE 1
#endif
#endif

namespace usvt::runtime {

namespace {

constexpr int kFaultSignals[] = {SIGSEGV, SIGBUS, SIGILL, SIGFPE, SIGABRT};
char g_program[64] = "usvt";
// The alternate stack: static, so a report needs no allocation.
alignas(16) char g_alt_stack[64 * 1024];

// Only async-signal-safe calls below: write(2), no allocation, no stdio.
void write_text(const char* text) {
  std::size_t left = std::strlen(text);
  while (left > 0) {
    const ssize_t n = ::write(STDERR_FILENO, text, left);
    if (n <= 0) return;
    text += n;
    left -= static_cast<std::size_t>(n);
  }
}

void write_hex(std::uintptr_t value) {
  char digits[2 + 2 * sizeof(value) + 1];
  char* p = digits + sizeof(digits) - 1;
  *p = '\0';
  do {
    *--p = "0123456789abcdef"[value & 0xf];
    value >>= 4;
  } while (value != 0);
  *--p = 'x';
  *--p = '0';
  write_text(p);
}

const char* signal_name(int sig) {
  switch (sig) {
    case SIGSEGV:
      return "SIGSEGV";
    case SIGBUS:
      return "SIGBUS";
    case SIGILL:
      return "SIGILL";
    case SIGFPE:
      return "SIGFPE";
    case SIGABRT:
      return "SIGABRT";
    default:
      return "a fault signal";
  }
}

void on_fault(int sig, siginfo_t* info, void* /*context*/) {
  write_text(g_program);
  write_text(": fatal ");
  write_text(signal_name(sig));
  if (sig != SIGABRT && info != nullptr) {
    write_text(" at address ");
    write_hex(reinterpret_cast<std::uintptr_t>(info->si_addr));
  }
  write_text("; call stack (resolve with addr2line -f -C -e BINARY OFFSET):\n");
#ifdef USVT_HAVE_BACKTRACE
  void* frames[64];
  const int n = ::backtrace(frames, 64);
  ::backtrace_symbols_fd(frames, n, STDERR_FILENO);
#else
  write_text("  (no backtrace on this C library)\n");
#endif
  // SA_RESETHAND restored the default action: the same signal now ends the process as it would have.
  ::raise(sig);
}

}  // namespace

void install_crash_report(const char* program) {
  static std::once_flag once;
  std::call_once(once, [program] {
    if (program != nullptr) {
      std::strncpy(g_program, program, sizeof(g_program) - 1);
      g_program[sizeof(g_program) - 1] = '\0';
    }
#ifdef USVT_HAVE_BACKTRACE
    // The first backtrace() loads the unwinder (it allocates): do it now, not in the handler.
    void* warm[1];
    (void)::backtrace(warm, 1);
#endif
    stack_t stack{};
    stack.ss_sp = g_alt_stack;
    stack.ss_size = sizeof(g_alt_stack);
    (void)::sigaltstack(&stack, nullptr);
    struct sigaction action {};
    action.sa_sigaction = on_fault;
    action.sa_flags = SA_SIGINFO | SA_ONSTACK | SA_RESETHAND;
    sigemptyset(&action.sa_mask);
    for (const int sig : kFaultSignals)
      (void)::sigaction(sig, &action, nullptr);
  });
}

}  // namespace usvt::runtime
