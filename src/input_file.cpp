#include "input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstring>

#include "blowout/errors.hpp"

namespace blowout::detail {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string errno_text(int e) {
  if (e == ENOENT || e == ENOTDIR) return "no such file";
  if (e == EACCES || e == EPERM) return "permission denied";
  if (e == EISDIR) return "it is a directory";
  return lower(std::strerror(e));
}

// What a file that is not a regular one is, for the message.
const char* kind_of(mode_t m) {
  if (S_ISDIR(m)) return nullptr;  // said as "it is a directory"
  if (S_ISFIFO(m)) return "a named pipe";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::string read_input_file(const std::string& path, std::string_view what) {
  const auto fail = [&](const std::string& why) -> std::string {
    throw InputError(path + ": cannot read " + std::string(what) + ": " + why);
  };
  const auto check_type = [&](const struct stat& st) {
    if (S_ISREG(st.st_mode)) return;
    if (S_ISDIR(st.st_mode)) fail("it is a directory");
    fail(std::string("it is ") + kind_of(st.st_mode) + ", not a regular file");
  };
  const auto check_size = [&](std::size_t n) {
    if (n > kMaxInputBytes)
      fail("it is larger than 16 MB (" + std::to_string(kMaxInputBytes) +
           " bytes), the most an input file may hold");
  };
  if (path.empty()) fail("no such file (empty path)");
  // Look before opening: opening a named pipe would block until a writer comes.
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) fail(errno_text(errno));
  check_type(st);
  check_size(static_cast<std::size_t>(st.st_size));
  // O_NONBLOCK: if the file was swapped for a pipe since, opening it does not block.
  const Fd f{::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK)};
  if (f.fd < 0) fail(errno_text(errno));
  if (::fstat(f.fd, &st) != 0) fail(errno_text(errno));
  check_type(st);
  // Read at most one byte past the limit (a file may grow, /proc files say size 0).
  std::string text;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(f.fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("read error: " + errno_text(errno));
    }
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    check_size(text.size());
  }
  return text;
}

}  // namespace blowout::detail
