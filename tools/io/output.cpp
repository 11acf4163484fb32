// SPDX-License-Identifier: MIT
#include "io/output.hpp"

#include "io/errors.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace gyrogonio::io {

namespace {
// Temporaries alive right now, so that a signal handler can unlink them (fixed storage: no
// allocation in the handler).
constexpr std::size_t kMaxTemps = 16;
constexpr std::size_t kMaxTempPath = 4096;
std::array<std::array<char, kMaxTempPath>, kMaxTemps> g_temps{};
std::array<std::atomic<bool>, kMaxTemps> g_used{};

int register_temp(const std::string& p) {
  if (p.size() >= kMaxTempPath) return -1;
  for (std::size_t i = 0; i < kMaxTemps; ++i) {
    bool expected = false;
    if (g_used[i].compare_exchange_strong(expected, true)) {
      std::memcpy(g_temps[i].data(), p.c_str(), p.size() + 1);
      return static_cast<int>(i);
    }
  }
  return -1;
}
void unregister_temp(int slot) {
  if (slot >= 0) g_used[static_cast<std::size_t>(slot)] = false;
}
}  // namespace

void remove_temporaries_on_signal() noexcept {
  for (std::size_t i = 0; i < kMaxTemps; ++i) {
    if (g_used[i]) ::unlink(g_temps[i].data());
  }
}

namespace {
extern "C" void cleanup_and_die(int sig) {
  remove_temporaries_on_signal();
  if (sig == SIGINT || sig == SIGTERM) ::_exit(130);  // README: interrupted
  // Every other signal keeps its default action (and the exit status a shell shows for it):
  // SA_RESETHAND restored it, SA_NODEFER lets it through at once.
  ::raise(sig);
}
}  // namespace

void install_cleanup_handlers() noexcept {
  struct sigaction sa {};
  sa.sa_handler = &cleanup_and_die;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND | SA_NODEFER;
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGPIPE, SIGQUIT, SIGUSR1, SIGUSR2, SIGALRM, SIGXCPU, SIGXFSZ, SIGVTALRM,
                  SIGPROF}) {
    struct sigaction old {};
    // A signal the parent set to be ignored (nohup's SIGHUP, a shell's SIGPIPE) stays ignored.
    if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    ::sigaction(sig, &sa, nullptr);
  }
}

bool same_file(const std::string& a, const std::string& b) {
  struct stat sa {}, sb {};
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

AtomicOutput::AtomicOutput(std::string path) : path_(std::move(path)) {
  if (is_stdout()) {
    f_ = stdout;
    return;
  }
  struct stat st {};
  if (::stat(path_.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    // A device, FIFO or the like (/dev/null, /dev/stdout, a named pipe): renaming over it would
    // replace it, so write to it directly; there is no partial file to protect there.
    if (S_ISDIR(st.st_mode)) throw IoError("cannot write '" + path_ + "': it is a directory");
    errno = 0;
    f_ = std::fopen(path_.c_str(), "wb");
    if (f_ == nullptr) throw_io_error("cannot write", path_);
    direct_ = true;
    return;
  }
  // Through a symbolic link, replace the file it points to, not the link.
  if (char* real = ::realpath(path_.c_str(), nullptr)) {
    target_ = real;
    std::free(real);
  } else {
    target_ = path_;
  }
  const auto slash = target_.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : target_.substr(0, slash));
  std::string base = slash == std::string::npos ? target_ : target_.substr(slash + 1);
  if (base.empty()) throw IoError("cannot write '" + path_ + "': it names a directory");
  // The temporary's name is 12 bytes longer than the destination's: shorten it so that any name
  // the directory accepts for the destination works (NAME_MAX is 255 on Linux file systems).
  const long name_max_l = ::pathconf(dir.c_str(), _PC_NAME_MAX);
  const std::size_t name_max = name_max_l > 0 ? static_cast<std::size_t>(name_max_l) : 255;
  constexpr std::size_t kDecoration = 12;  // "." + ".tmp-XXXXXX"
  if (base.size() + kDecoration > name_max) base.resize(name_max > kDecoration + 1 ? name_max - kDecoration : 1);
  std::string templ = dir + "/." + base + ".tmp-XXXXXX";
  // No signal between creating the temporary and registering it for the cleanup handler: blocked
  // here, a signal is delivered at the restore below, when the handler can see the file.
  sigset_t all{}, before{};
  sigfillset(&all);
  ::pthread_sigmask(SIG_BLOCK, &all, &before);
  errno = 0;
  const int fd = ::mkstemp(templ.data());
  if (fd < 0) {
    const int err = errno;
    ::pthread_sigmask(SIG_SETMASK, &before, nullptr);
    errno = err;
    throw_io_error("cannot create a temporary file in the directory of", path_);
  }
  tmp_ = templ;
  slot_ = register_temp(tmp_);
  ::pthread_sigmask(SIG_SETMASK, &before, nullptr);
  // Permissions: those of the file being replaced (and its owner and group where we may set
  // them), else those a new file would get (mkstemp makes 0600).
  struct stat dst {};
  if (::stat(target_.c_str(), &dst) == 0 && S_ISREG(dst.st_mode)) {
    if (::fchown(fd, dst.st_uid, dst.st_gid) != 0) {
      // Not ours to give away (not root): the replacement belongs to us, as any new file would.
    }
    ::fchmod(fd, dst.st_mode & 07777);
  } else {
    const mode_t mask = ::umask(0);
    ::umask(mask);
    ::fchmod(fd, 0666 & ~mask);
  }
  f_ = ::fdopen(fd, "wb");
  if (f_ == nullptr) {
    ::close(fd);
    ::unlink(tmp_.c_str());
    throw_io_error("cannot write", tmp_);
  }
}

AtomicOutput::~AtomicOutput() {
  if (is_stdout()) {
    std::fflush(stdout);
    return;
  }
  if (direct_) {
    if (f_ != nullptr) std::fclose(f_);
    return;
  }
  if (!committed_) {
    if (f_ != nullptr) std::fclose(f_);
    ::unlink(tmp_.c_str());
    unregister_temp(slot_);
  }
}

void AtomicOutput::write(std::string_view data) {
  if (data.empty()) return;
  errno = 0;
  if (std::fwrite(data.data(), 1, data.size(), f_) != data.size() || std::ferror(f_)) {
    throw_io_error("cannot write", is_stdout() ? std::string("standard output") : path_);
  }
}

void AtomicOutput::commit() {
  if (committed_) return;
  if (is_stdout()) {
    committed_ = true;
    errno = 0;
    if (std::fflush(stdout) != 0 || std::ferror(stdout)) throw_io_error("cannot write", "standard output");
    return;
  }
  if (direct_) {
    committed_ = true;
    errno = 0;
    const bool ok = std::fclose(f_) == 0;
    f_ = nullptr;
    if (!ok) throw_io_error("cannot write", path_);
    return;
  }
  errno = 0;
  bool ok = std::fflush(f_) == 0;
  ok = ok && ::fsync(::fileno(f_)) == 0;
  const int saved = errno;
  ok = (std::fclose(f_) == 0) && ok;
  f_ = nullptr;
  if (!ok) {
    errno = saved;
    ::unlink(tmp_.c_str());
    unregister_temp(slot_);
    committed_ = true;
    throw_io_error("cannot write", path_);
  }
  if (::rename(tmp_.c_str(), target_.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp_.c_str());
    unregister_temp(slot_);
    committed_ = true;
    errno = e;
    throw_io_error("cannot replace", path_);
  }
  unregister_temp(slot_);
  committed_ = true;
}

void write_file_atomically(const std::string& path, std::string_view data) {
  AtomicOutput out(path);
  out.write(data);
  out.commit();
}

}  // namespace gyrogonio::io
