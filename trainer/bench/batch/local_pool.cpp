// Local worker processes of the batch runner: fork + exec of this program per job.
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <stdexcept>

#include "trainer/bench/batch/pool.hpp"

namespace lsp::trainer::batch::detail {
namespace {

class LocalPool final : public Pool {
 public:
  LocalPool(int jobs, std::string program, std::vector<std::string> args) : jobs_(jobs), program_(std::move(program)), args_(std::move(args)) {
    if (jobs_ < 1 || jobs_ > 256) throw std::invalid_argument("--jobs = " + std::to_string(jobs_) + " is outside [1, 256]");
  }
  ~LocalPool() override {
    // Only reached on an exception: the children must not outlive the runner.
    for (const auto& [pid, t] : running_) ::kill(pid, SIGKILL);
    for (const auto& [pid, t] : running_) ::waitpid(pid, nullptr, 0);
  }

  int slots() const override { return jobs_; }

  void start(const Ticket& t) override {
    const std::string dir = t.at("dir").get<std::string>();
    const std::string job_file = dir + "/job.json", log = dir + "/log.txt";
    std::vector<std::string> argv_s = {program_};
    argv_s.insert(argv_s.end(), args_.begin(), args_.end());
    argv_s.push_back("--job-spec");
    argv_s.push_back(job_file);
    std::vector<char*> argv;
    for (auto& s : argv_s) argv.push_back(s.data());
    argv.push_back(nullptr);
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error(std::string("batch: fork failed: ") + std::strerror(errno));
    if (pid == 0) {
      // Child: only async-signal-safe calls until exec. Die with the runner (kill -9 included), so a
      // restarted batch never races an orphan on the same job.
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(127);
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        ::dup2(fd, 1);
        ::dup2(fd, 2);
        ::close(fd);
      }
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    running_[pid] = t;
  }

  Finished wait() override {
    for (;;) {
      int status = 0;
      const pid_t pid = ::waitpid(-1, &status, 0);
      if (pid < 0) {
        if (errno == EINTR) continue;
        throw std::runtime_error(std::string("batch: waitpid failed: ") + std::strerror(errno));
      }
      const auto it = running_.find(pid);
      if (it == running_.end()) continue;  // not one of ours
      const Ticket t = it->second;
      running_.erase(it);
      Finished f;
      f.id = t.at("id").get<std::string>();
      const std::string dir = t.at("dir").get<std::string>();
      if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
        std::ifstream in(dir + "/result.json");
        try {
          const nlohmann::json r = nlohmann::json::parse(in);
          f.row = r.at("row").get<Row>();
          f.ok = true;
        } catch (const std::exception& e) {
          f.error = "its result '" + dir + "/result.json' cannot be read: " + e.what();
        }
      } else {
        f.error = (WIFEXITED(status) ? "exit code " + std::to_string(WEXITSTATUS(status)) : "killed by signal " + std::to_string(WTERMSIG(status))) +
                  "; its log is '" + dir + "/log.txt'";
      }
      return f;
    }
  }

 private:
  int jobs_;
  std::string program_;
  std::vector<std::string> args_;
  std::map<pid_t, Ticket> running_;
};

}  // namespace

std::unique_ptr<Pool> make_local_pool(int jobs, const std::string& program, const std::vector<std::string>& worker_args) {
  return std::make_unique<LocalPool>(jobs, program, worker_args);
}

}  // namespace lsp::trainer::batch::detail
