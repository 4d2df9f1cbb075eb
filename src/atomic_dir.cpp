#include "blowout/atomic_dir.hpp"

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "blowout/errors.hpp"

namespace blowout {

namespace fs = std::filesystem;

std::string errno_text(int e) {
  char buf[256];
  // GNU strerror_r returns the message (maybe not in buf).
  return ::strerror_r(e, buf, sizeof buf);
}

namespace {

bool is_dir(const fs::path& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

bool path_exists(const fs::path& p) {
  struct stat st;
  return ::lstat(p.c_str(), &st) == 0;
}

// Removes the temporary directories in dir named prefix + a process id that a process
// which no longer runs left behind (killed before it could clean up).
void remove_stale(const fs::path& dir, const std::string& prefix) {
  std::error_code ec;
  std::vector<fs::path> stale;
  for (fs::directory_iterator it(dir.empty() ? fs::path(".") : dir, ec), end; !ec && it != end;
       it.increment(ec)) {
    const std::string n = it->path().filename().string();
    if (n.size() <= prefix.size() || n.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = n.substr(prefix.size());
    if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(digits));
    if (pid > 0 && pid != ::getpid() && ::kill(pid, 0) != 0 && errno == ESRCH)
      stale.push_back(it->path());
  }
  for (const fs::path& p : stale) fs::remove_all(p, ec);
}

}  // namespace

StagedDir::StagedDir(fs::path target, bool stale) : target_(std::move(target)) {
  if (target_.empty()) throw InputError("output directory: empty path");
  target_ = target_.lexically_normal();
  if (!target_.has_filename()) target_ = target_.parent_path();  // "a/b/" is "a/b"
  existed_ = path_exists(target_);
  if (existed_ && !is_dir(target_))
    throw InputError(target_.string() + ": cannot write output: it exists and is not a directory");
  const std::string tag_prefix = ".blowout-tmp.", tag = tag_prefix + std::to_string(::getpid());
  if (existed_) {
    tmp_ = target_ / tag;
  } else {
    // The missing parents, outermost first.
    std::vector<fs::path> missing;
    for (fs::path p = target_.parent_path(); !p.empty() && !path_exists(p); p = p.parent_path()) {
      missing.insert(missing.begin(), p);
      if (p == p.parent_path()) break;
    }
    for (const fs::path& p : missing) {
      if (::mkdir(p.c_str(), 0777) != 0) {
        const int e = errno;
        if (e == EEXIST && is_dir(p)) continue;  // made meanwhile by another
        cleanup();
        throw InputError(target_.string() + ": cannot create output directory: " + errno_text(e));
      }
      created_.push_back(p);
    }
    tmp_ = target_.parent_path() / (target_.filename().string() + tag);
  }
  // A killed run left its staging beside the target when the target did not exist yet,
  // inside it when it did: both are looked for.
  if (stale) {
    remove_stale(target_.parent_path(), target_.filename().string() + tag_prefix);
    if (existed_) remove_stale(target_, tag_prefix);
  }
  if (::mkdir(tmp_.c_str(), 0777) != 0) {
    const int e = errno;
    cleanup();
    throw InputError(target_.string() +
                     (existed_ ? ": cannot write output: " : ": cannot create output directory: ") +
                     errno_text(e));
  }
}

StagedDir::~StagedDir() {
  if (!committed_) cleanup();
}

void StagedDir::cleanup() {
  std::error_code ec;
  if (!tmp_.empty()) fs::remove_all(tmp_, ec);
  for (auto p = created_.rbegin(); p != created_.rend(); ++p) ::rmdir(p->c_str());
  created_.clear();
  tmp_.clear();
}

std::string StagedDir::named(std::string message) const {
  const std::string from = tmp_.string(), to = target_.string();
  if (from.empty()) return message;
  for (std::size_t p = 0; (p = message.find(from, p)) != std::string::npos; p += to.size())
    message.replace(p, from.size(), to);
  return message;
}

void StagedDir::write(const std::function<void(const fs::path&)>& write) {
  try {
    write(tmp_);
  } catch (const InputError& e) {
    throw InputError(named(e.what()));
  }
}

bool StagedDir::takes(const fs::path& rel, bool directory) const {
  const fs::path dest = target_ / rel;
  struct stat st;
  if (::lstat(dest.c_str(), &st) != 0) return false;
  if (directory) {
    if (S_ISDIR(st.st_mode) || is_dir(dest)) return true;  // is_dir follows a link
    throw InputError(dest.string() + ": cannot write output directory: " +
                     (S_ISREG(st.st_mode) ? "a file" : "something other than a directory") +
                     " has its name");
  }
  if (S_ISREG(st.st_mode)) return true;
  throw InputError(dest.string() + ": cannot write output file: " +
                   (S_ISDIR(st.st_mode) ? "a directory" : "something other than a file") +
                   " has its name");
}

void StagedDir::commit() {
  if (!existed_) {
    if (::rename(tmp_.c_str(), target_.c_str()) != 0) {
      const int e = errno;
      throw InputError(target_.string() + ": cannot create output directory: " + errno_text(e));
    }
    committed_ = true;
    return;
  }
  // What to move, relative to both roots, every name checked before anything moves: a
  // file over a file (or over nothing), a directory the target lacks as a whole, and
  // into a directory the target has (or a link to one), its entries one by one.
  std::vector<fs::path> moves;
  std::function<void(const fs::path&)> plan = [&](const fs::path& rel) {
    for (const auto& entry : fs::directory_iterator(tmp_ / rel)) {
      const fs::path r = rel / entry.path().filename();
      const bool directory = entry.is_directory();
      if (takes(r, directory) && directory) {
        plan(r);  // into the target's directory
        continue;
      }
      moves.push_back(r);  // a file, or a directory the target lacks
    }
  };
  try {
    plan({});
  } catch (const fs::filesystem_error& e) {
    throw InputError(named(target_.string() + ": cannot write output: " + e.code().message()));
  }
  std::sort(moves.begin(), moves.end());  // in a fixed order, whatever the file system's

  // Each file replaces its namesake atomically (rename). The file replaced is kept first
  // (a hard link, else a copy), so that a move that fails takes back the ones before it:
  // the commit is whole or leaves the target as it was (as far as the undoing can).
  const fs::path kept = tmp_ / ".blowout-replaced";
  struct Done {
    fs::path rel;
    bool replaced;
  };
  std::vector<Done> done;
  auto undo = [&] {
    for (auto d = done.rbegin(); d != done.rend(); ++d) {
      const fs::path dest = target_ / d->rel;
      if (d->replaced)
        ::rename((kept / d->rel).c_str(), dest.c_str());
      else
        ::rename(dest.c_str(), (tmp_ / d->rel).c_str());
    }
  };
  for (const fs::path& r : moves) {
    const fs::path dest = target_ / r;
    struct stat st;
    const bool replaced = ::lstat(dest.c_str(), &st) == 0;
    int e = 0;
    if (replaced) {
      std::error_code ec;
      fs::create_directories((kept / r).parent_path(), ec);
      if (::link(dest.c_str(), (kept / r).c_str()) != 0 &&
          !fs::copy_file(dest, kept / r, fs::copy_options::overwrite_existing, ec))
        e = ec ? ec.value() : errno;
    }
    if (e == 0 && ::rename((tmp_ / r).c_str(), dest.c_str()) != 0) e = errno;
    if (e != 0) {
      undo();
      throw InputError(dest.string() + ": cannot write output file: " + errno_text(e) +
                       "; the files replaced before it were put back");
    }
    done.push_back({r, replaced});
  }
  std::error_code ec;
  fs::remove_all(tmp_, ec);  // the directories whose entries were moved, the replaced files
  committed_ = true;
}

}  // namespace blowout
