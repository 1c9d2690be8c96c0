#pragma once
// Exit codes of the stage processes and tools. usvt-launch, systemd units and the tests read them.

namespace usvt::runtime {

inline constexpr int kExitOk = 0;
// The run failed: nothing usable to work on (e.g. no usable detection row), a result that could not be
// written, a sequence whose every frame failed.
inline constexpr int kExitFailure = 1;
// Bad command line, configuration or input path: refused before any work, the key or path named.
inline constexpr int kExitUsage = 2;
// DDS could not be set up (participant, topics, readers, writers, waitset).
inline constexpr int kExitDdsSetup = 3;
// DDS failed while running (a wait or an acknowledgement failed).
inline constexpr int kExitDdsFailure = 4;
// An input source cannot go on at all (ingest).
inline constexpr int kExitSourceFailed = 5;

}  // namespace usvt::runtime
