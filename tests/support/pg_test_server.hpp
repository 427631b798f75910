// A throw-away PostgreSQL server for tests and benchmarks: a fresh cluster (copied from a cached
// initdb template), started on a free port with fsync=off (tests only: a crash of the machine may
// lose it, which no test cares about), stopped and removed by the destructor.
#pragma once

#include <fcntl.h>
#include <netinet/in.h>
#include <pwd.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace urbantoll::test {

class PgTestServer {
 public:
  /// Throws std::runtime_error with what is missing or what failed (the server's log appended):
  /// the PostgreSQL tests are a requirement, they fail without a server (never skip).
  PgTestServer() {
    bin_ = find_bin_dir();
    char tmpl[] = "/tmp/urbantoll_pg_XXXXXX";
    if (!::mkdtemp(tmpl)) throw std::runtime_error("PgTestServer: mkdtemp failed");
    dir_ = tmpl;
    owner_prefix_ = run_as_prefix();
    chown_to_runner(dir_);
    const std::string tmpl_dir = ensure_template();
    run_or_throw("cp -a " + tmpl_dir + " " + data_dir(), "copy the template cluster");
    std::string last_error;
    for (int attempt = 0; attempt < 3 && !started_; ++attempt) {  // a free port may be taken meanwhile
      port_ = free_port();
      started_ = std::system((owner_prefix_ + bin_ + "/pg_ctl -D " + data_dir() + " -l " + dir_ +
                              "/log -w -t 30 -o \"-p " + std::to_string(port_) + " -k " + dir_ +
                              " -c listen_addresses=127.0.0.1 -c fsync=off -c synchronous_commit=off"
                              " -c full_page_writes=off\" start > " +
                              dir_ + "/pg_ctl.out 2>&1")
                                 .c_str()) == 0;
      if (!started_) last_error = read_file(dir_ + "/log");
    }
    if (!started_) {
      cleanup();
      throw std::runtime_error("PgTestServer: pg_ctl start failed 3 times; server log:\n" + last_error);
    }
  }
  ~PgTestServer() { cleanup(); }
  PgTestServer(const PgTestServer&) = delete;
  PgTestServer& operator=(const PgTestServer&) = delete;

  int port() const { return port_; }
  /// The URL of database `db` on this server (user postgres, trust authentication, TCP).
  std::string url(const std::string& db = "postgres") const {
    return "postgresql://postgres@127.0.0.1:" + std::to_string(port_) + "/" + db;
  }
  /// Creates a fresh database and returns its URL.
  std::string create_database() {
    static std::atomic<int> counter{0};
    const std::string name = "t" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
    run_or_throw(bin_ + "/createdb -h 127.0.0.1 -p " + std::to_string(port_) + " -U postgres " + name,
                 "createdb " + name);
    return url(name);
  }
  /// psql -c `sql` on database `db`; the output (tuples only, unaligned).
  std::string psql(const std::string& db, const std::string& sql) const {
    const std::string sql_file = dir_ + "/psql.sql";
    std::ofstream(sql_file) << sql;
    return run_or_throw(bin_ + "/psql -X -q -A -t -v ON_ERROR_STOP=1 -h 127.0.0.1 -p " +
                            std::to_string(port_) + " -U postgres -d " + db + " -f " + sql_file,
                        "psql");
  }

 private:
  std::string data_dir() const { return dir_ + "/data"; }

  // The newest /usr/lib/postgresql/<version>/bin with initdb and pg_ctl.
  static std::string find_bin_dir() {
    const std::filesystem::path root = "/usr/lib/postgresql";
    std::vector<int> versions;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(root, ec)) {
      const std::string name = e.path().filename().string();
      if (!name.empty() && std::all_of(name.begin(), name.end(), ::isdigit) &&
          std::filesystem::exists(e.path() / "bin" / "initdb") &&
          std::filesystem::exists(e.path() / "bin" / "pg_ctl"))
        versions.push_back(std::stoi(name));
    }
    if (versions.empty())
      throw std::runtime_error(
          "PgTestServer: no PostgreSQL server binaries (/usr/lib/postgresql/<version>/bin/initdb); install "
          "the "
          "'postgresql' package (deploy/install-deps.sh): the PostgreSQL store tests require them");
    return (root / std::to_string(*std::max_element(versions.begin(), versions.end())) / "bin").string();
  }

  // initdb refuses to run as root: then the cluster belongs to the 'postgres' user (created by the
  // postgresql package) and every server command runs through runuser.
  static std::string run_as_prefix() {
    if (::geteuid() != 0) return "";
    if (!::getpwnam("postgres"))
      throw std::runtime_error(
          "PgTestServer: running as root and there is no 'postgres' user to run the server");
    return "runuser -u postgres -- ";
  }
  void chown_to_runner(const std::string& path) const {
    if (owner_prefix_.empty()) return;
    const struct passwd* pw = ::getpwnam("postgres");
    if (::chown(path.c_str(), pw->pw_uid, pw->pw_gid) != 0)
      throw std::runtime_error("PgTestServer: cannot chown " + path + " to postgres");
  }

  // initdb takes seconds (more on a busy machine); a cluster made once per user and server version
  // is copied for each server (under a lock: parallel test processes make it once).
  std::string ensure_template() const {
    const std::string version = std::filesystem::path(bin_).parent_path().filename().string();
    const std::string base = "/tmp/urbantoll_pg_template_" + std::to_string(::geteuid()) + "_" + version;
    const std::string lock_path = base + ".lock";
    const int fd = ::open(lock_path.c_str(), O_CREAT | O_RDWR, 0600);
    if (fd < 0 || ::flock(fd, LOCK_EX) != 0)
      throw std::runtime_error("PgTestServer: cannot lock " + lock_path);
    std::string error;
    if (!std::filesystem::exists(base + "/PG_VERSION")) {
      const std::string staging = base + ".new";
      std::filesystem::remove_all(staging);
      std::filesystem::create_directory(staging);
      chown_to_runner(staging);
      const std::string log = dir_ + "/initdb.log";
      if (std::system(
              (owner_prefix_ + bin_ + "/initdb -D " + staging + " -A trust -U postgres -N > " + log + " 2>&1")
                  .c_str()) != 0)
        error = "initdb failed:\n" + read_file(log);
      else
        std::filesystem::rename(staging, base);
    }
    ::close(fd);  // releases the lock
    if (!error.empty()) throw std::runtime_error("PgTestServer: " + error);
    return base;
  }

  static int free_port() {
    const int s = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    if (s < 0 || ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
        ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) != 0)
      throw std::runtime_error("PgTestServer: cannot find a free port");
    ::close(s);
    return ntohs(a.sin_port);
  }

  // Runs `cmd` (output to a file); returns its output, throws with it on failure.
  std::string run_or_throw(const std::string& cmd, const std::string& what) const {
    const std::string out = dir_ + "/cmd.out";
    const bool ok = std::system((cmd + " > " + out + " 2>&1").c_str()) == 0;
    const std::string text = read_file(out);
    if (!ok) throw std::runtime_error("PgTestServer: " + what + " failed: " + text);
    return text;
  }

  static std::string read_file(const std::string& path) {
    std::ifstream f(path);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  }

  void cleanup() {
    if (started_)
      std::system(
          (owner_prefix_ + bin_ + "/pg_ctl -D " + data_dir() + " -m fast -w stop > /dev/null 2>&1").c_str());
    started_ = false;
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  std::string bin_, dir_, owner_prefix_;
  int port_ = 0;
  bool started_ = false;
};

/// One server per test process, started at first use, stopped at exit.
inline PgTestServer& shared_pg_server() {
  static PgTestServer server;
  return server;
}

}  // namespace urbantoll::test
