#include "deploy/cli/security_cmd.h"

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "common/atomic_file.h"
#include "common/dds/security.h"
#include "common/dds/security_documents.h"
#include "common/status.h"
#include "deploy/cli/command.h"

namespace dfc::deploy {
namespace {

namespace fs = std::filesystem;

// `openssl ARGS...` (no shell), its output kept for the error message.
Status Openssl(const std::vector<std::string>& args) {
  // argv before fork: the child of a threaded process may only call async-signal-safe functions.
  std::vector<char*> argv = {const_cast<char*>("openssl")};
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  int pipe_fd[2];
  if (pipe(pipe_fd) != 0) return Status::Error("pipe() failed");
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(pipe_fd[1], STDOUT_FILENO);
    dup2(pipe_fd[1], STDERR_FILENO);
    close(pipe_fd[0]);
    close(pipe_fd[1]);
    execvp("openssl", argv.data());
    _exit(127);
  }
  close(pipe_fd[1]);
  std::string output;
  char buf[512];
  for (ssize_t n; (n = read(pipe_fd[0], buf, sizeof(buf))) > 0;) output.append(buf, n);
  close(pipe_fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return Status::Ok();
  std::string command = "openssl";
  for (const auto& a : args) command += " " + a;
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
    return Status::Error("the openssl command was not found; install Debian's openssl package");
  }
  return Status::Error("`" + command + "` failed: " + output);
}

// Every file and directory under `root`, and `root` itself, fsynced: openssl does not fsync what
// it writes, and the rename that publishes the directory must not outrun its contents.
Status SyncTree(const fs::path& root) {
  std::error_code ec;
  for (fs::recursive_directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec)) {
    const bool directory = it->is_directory(ec);
    const std::string path = it->path().string();
    DFC_RETURN_IF_ERROR(directory ? FsyncDirectory(path) : FsyncFile(path));
  }
  if (ec) return Status::Error("cannot list " + root.string() + " to fsync it: " + ec.message());
  return FsyncDirectory(root.string());
}

// Now plus `days`, as the permissions documents write time: "YYYY-MM-DDThh:mm:ss" (UTC).
std::string IsoUtc(long long days) {
  const std::time_t t = std::time(nullptr) + static_cast<std::time_t>(days) * 86400;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

Status Sign(const fs::path& dir, const fs::path& xml, const fs::path& p7s) {
  return Openssl({"smime", "-sign", "-text", "-in", xml.string(), "-out", p7s.string(), "-signer",
                  (dir / "ca.pem").string(), "-inkey", (dir / "ca.key").string()});
}

Status NewKey(const fs::path& path) {
  DFC_RETURN_IF_ERROR(Openssl({"genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:P-256",
                               "-out", path.string()}));
  chmod(path.c_str(), 0600);
  return Status::Ok();
}

// Everything in `dir` (which exists and is empty).
Status MakeDirectory(const fs::path& dir, int days) {
  const std::string d = std::to_string(days);
  // The CA: identity CA and permissions CA of the run. Its subject carries the time it was made,
  // so two runs' CAs read apart in `openssl x509 -subject`.
  DFC_RETURN_IF_ERROR(NewKey(dir / "ca.key"));
  DFC_RETURN_IF_ERROR(Openssl({"req", "-x509", "-new", "-key", (dir / "ca.key").string(), "-sha256",
                               "-days", d, "-subj", "/O=dfc/CN=dfc run CA " + IsoUtc(0), "-addext",
                               "basicConstraints=critical,CA:TRUE", "-addext",
                               "keyUsage=critical,digitalSignature,keyCertSign,cRLSign", "-out",
                               (dir / "ca.pem").string()}));
  DFC_RETURN_IF_ERROR(WriteFileAtomically((dir / "governance.xml").string(), dds::GovernanceXml()));
  DFC_RETURN_IF_ERROR(Sign(dir, dir / "governance.xml", dir / "governance.p7s"));
  std::mt19937_64 rng(std::random_device{}());
  for (const std::string& role : dds::SecurityRoles()) {
    const fs::path r = dir / role;
    fs::create_directory(r);
    DFC_RETURN_IF_ERROR(NewKey(r / "key.pem"));
    DFC_RETURN_IF_ERROR(
        Openssl({"req", "-new", "-key", (r / "key.pem").string(), "-subj",
                 dds::RoleSubjectForOpenssl(role), "-out", (r / "cert.csr").string()}));
    DFC_RETURN_IF_ERROR(
        Openssl({"x509", "-req", "-in", (r / "cert.csr").string(), "-CA", (dir / "ca.pem").string(),
                 "-CAkey", (dir / "ca.key").string(), "-set_serial", std::to_string(rng() >> 2),
                 "-days", d, "-sha256", "-out", (r / "cert.pem").string()}));
    fs::remove(r / "cert.csr");
    DFC_RETURN_IF_ERROR(WriteFileAtomically((r / "permissions.xml").string(),
                                            dds::PermissionsXml(role, IsoUtc(0), IsoUtc(days))));
    DFC_RETURN_IF_ERROR(Sign(dir, r / "permissions.xml", r / "permissions.p7s"));
  }
  return Status::Ok();
}

}  // namespace

Status MakeSecurityDirectory(const std::string& out, int days) {
  const fs::path dir = fs::absolute(out);
  std::error_code ec;
  if (fs::exists(dir) && !fs::is_empty(dir, ec)) {
    return Status::Error(dir.string() +
                         " exists and is not empty: give a new directory (a run's certificates "
                         "are never overwritten in place)");
  }
  // Made under a temporary name beside it, then renamed: a directory named `out` is complete.
  const fs::path tmp = dir.string() + ".tmp-" + std::to_string(getpid());
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp, ec);
  if (ec) return Status::Error("cannot create " + tmp.string() + ": " + ec.message());
  Status made = MakeDirectory(tmp, days);
  if (made.ok()) made = SyncTree(tmp);
  if (!made.ok()) {
    fs::remove_all(tmp, ec);
    return made;
  }
  fs::remove(dir, ec);  // an empty directory, if any
  fs::rename(tmp, dir, ec);
  if (ec) return Status::Error("cannot rename " + tmp.string() + ": " + ec.message());
  // The rename is durable only once the parent directory's entry is.
  return FsyncDirectory(DirectoryOf(dir.string()));
}

namespace {

int Init(const std::string& out, int days) {
  const fs::path dir = fs::absolute(out);
  std::error_code ec;
  const bool taken = fs::exists(dir) && !fs::is_empty(dir, ec);  // a wrong invocation: exit 2
  if (Status s = MakeSecurityDirectory(out, days); !s.ok()) {
    return Fail("security init", s.message(), taken ? 2 : 1);
  }
  std::cout << "security init: " << dir.string() << ": CA, governance, and identity + permissions"
            << " for ";
  for (const auto& role : dds::SecurityRoles()) std::cout << role << " ";
  std::cout << "(valid " << days << " days)\n"
            << "  use: dfc launch --security " << dir.string() << " ...\n"
            << "  keep " << (dir / "ca.key").string()
            << " on this machine: no process needs it; copy the rest as docs/security.md says\n";
  return 0;
}

int Check(const std::string& dir, const std::vector<std::string>& roles) {
  int failures = 0;
  if (auto plugins = dds::SecurityPluginDir(); !plugins.ok()) {
    std::cout << "plugins: " << plugins.status().message() << "\n";
    ++failures;
  } else {
    std::cout << "plugins: ok (" << *plugins << ")\n";
  }
  for (const auto& role : roles.empty() ? dds::SecurityRoles() : roles) {
    StatusOr<dds::SecurityFiles> files = dds::RoleSecurityFiles(dir, role);
    const Status s = files.ok() ? dds::CheckSecurityFiles(*files) : files.status();
    std::cout << role << ": " << (s.ok() ? std::string("ok") : s.message()) << "\n";
    failures += s.ok() ? 0 : 1;
  }
  return failures == 0 ? 0 : 1;
}

}  // namespace

void AddSecurityCommands(CLI::App& app) {
  CLI::App* security = app.add_subcommand(
      "security", "DDS Security for a run: make its certificates (init), check them (check)");
  security->require_subcommand(1);

  struct InitFlags {
    std::string out;
    int days = 365;
  };
  auto init = std::make_shared<InitFlags>();
  CLI::App* init_cmd = security->add_subcommand(
      "init",
      "Make a run's security directory: a CA, an identity certificate and signed permissions per "
      "role (launcher, replay, learner, actor, monitor) and the signed governance (encrypted, "
      "authenticated, access-controlled), with Debian's openssl CLI");
  init_cmd->add_option("--out", init->out, "directory to create (must not exist, or be empty)")
      ->required();
  init_cmd->add_option("--days", init->days, "validity of the CA, certificates and permissions")
      ->check(CLI::Range(1, 36500))
      ->capture_default_str();
  OnRun(init_cmd, [init] { return Init(init->out, init->days); });

  struct CheckFlags {
    std::string dir;
    std::vector<std::string> roles;
  };
  auto check = std::make_shared<CheckFlags>();
  CLI::App* check_cmd = security->add_subcommand(
      "check",
      "Check a security directory as every process does at start: files present, in date, "
      "signed by the run's CA; one line per role; exit 1 if any is not ok");
  check_cmd->add_option("dir", check->dir, "the security directory")->required();
  check_cmd->add_option("--role", check->roles, "only these roles (default: all)");
  OnRun(check_cmd, [check] { return Check(check->dir, check->roles); });
}

}  // namespace dfc::deploy
