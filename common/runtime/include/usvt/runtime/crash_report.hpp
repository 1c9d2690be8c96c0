#pragma once
// A stage killed by a fault signal (SIGSEGV, SIGBUS, SIGILL, SIGFPE, SIGABRT) first writes one line naming
// the signal and the faulting address, then its call stack (glibc's backtrace, frames as binary(+offset):
// resolve them with `addr2line -f -C -e <binary> <offset>`), to stderr, which the launcher and journald keep.
// The signal's default action then runs as before (a core dump where enabled, the parent sees the signal).

namespace usvt::runtime {

// Installs the handlers once per process, with an alternate stack for the calling thread (so a stack overflow
// of the main thread is reported too). `program` (copied, at most 63 characters) starts the report line.
// Later calls do nothing. usvt::runtime::Service installs it, so every stage process has it.
void install_crash_report(const char* program);

}  // namespace usvt::runtime
