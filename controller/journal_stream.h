#pragma once
// Log levels for journald. Under systemd the controller's stdout and stderr are streams into the
// journal, and a line that starts with "<N>" (sd-daemon(3): <3> error, <4> warning, <6> info) is
// stored at syslog level N, so `journalctl -u burrow -p warning` shows only what went wrong.
// systemd says which stream is the journal in JOURNAL_STREAM ("<device>:<inode>" of that stream);
// on a terminal or a pipe the prefix is left out, so the text reads the same as before.
// Not real-time (getenv, fstat); the loop never prints.

#include <cstdio>
#include <cstdlib>

#include <sys/stat.h>

namespace burrow::controller {

enum class JournalLevel { kError = 3, kWarning = 4, kInfo = 6 };

// True if file descriptor `fd` is the journal stream JOURNAL_STREAM names.
inline bool IsJournalStream(int fd) {
  const char* stream = std::getenv("JOURNAL_STREAM");
  unsigned long long device = 0, inode = 0;
  if (stream == nullptr || std::sscanf(stream, "%llu:%llu", &device, &inode) != 2) return false;
  struct stat info {};
  return fstat(fd, &info) == 0 && static_cast<unsigned long long>(info.st_dev) == device &&
         static_cast<unsigned long long>(info.st_ino) == inode;
}

// The "<N>" prefix of `level` when `journal` is true, else "".
inline const char* JournalPrefix(JournalLevel level, bool journal) {
  if (!journal) return "";
  switch (level) {
    case JournalLevel::kError:
      return "<3>";
    case JournalLevel::kWarning:
      return "<4>";
    case JournalLevel::kInfo:
      break;
  }
  return "<6>";
}

// The prefix for a line written to stderr (checked once per process).
inline const char* StderrLevel(JournalLevel level) {
  static const bool journal = IsJournalStream(2);
  return JournalPrefix(level, journal);
}

}  // namespace burrow::controller
