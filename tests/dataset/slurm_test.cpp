// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "dataset/slurm.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <net/if.h>
#include <sched.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/mount.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/statfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "dataset/assemble.h"
#include "dataset/generator.h"
#include "dataset_test_names.h"
#include "tests/support/require.h"

namespace celestim {
namespace {

class DatasetSlurm : public TempDirTest {
 protected:
  SlurmOptions Options() {
    SmallDataset d;
    d.samples = 8;
    d.size_px = 32;
    d.postproc = false;
    WriteText(dir_ / "ds.json", DatasetJson(d));
    SlurmOptions o;
    o.dataset_file = (dir_ / "ds.json").string();
    o.output_dir = (dir_ / "out").string();
    o.shards = 4;
    o.partition = "debug";
    o.cpus_per_task = 1;
    o.celestim_binary = CELESTIM_BINARY;
    return o;
  }
};

TEST_F(DatasetSlurm, DryRunWritesAnArrayOfTheIncompleteShardsAndAMerge) {
  SlurmOptions o = Options();
  o.dry_run = true;
  SlurmSubmission s = SubmitSlurm(o);
  EXPECT_EQ(s.shards, (std::vector<int>{1, 2, 3, 4}));
  const std::string script = ReadBytes(s.generate_script);
  EXPECT_THAT(script, HasSubstr("#SBATCH --array=1,2,3,4\n"));
  EXPECT_THAT(script, HasSubstr("#SBATCH --partition=debug\n"));
  EXPECT_THAT(script, HasSubstr("--shard \"${SLURM_ARRAY_TASK_ID}/4\""));
  EXPECT_THAT(ReadBytes(s.merge_script), HasSubstr("dataset merge '" + o.output_dir + "'"));
  ASSERT_EQ(s.commands.size(), 2u);
  EXPECT_THAT(s.commands[1], HasSubstr("--dependency=afterok:"));
  // Shards 1 and 3 done: a rerun submits 2 and 4 only.
  const DatasetConfig config = LoadDatasetConfig(o.dataset_file);
  for (const int k : {1, 3}) GenerateShard(config, o.output_dir, k, 4);
  s = SubmitSlurm(o);
  EXPECT_EQ(s.shards, (std::vector<int>{2, 4}));
  EXPECT_THAT(ReadBytes(s.generate_script), HasSubstr("#SBATCH --array=2,4\n"));
}

TEST_F(DatasetSlurm, SubmitsTheMergeAfterTheArrayJob) {
  // A stand-in sbatch that logs its arguments and answers like `sbatch --parsable`.
  const fs::path fake = dir_ / "sbatch";
  WriteText(fake,
            "#!/bin/sh\necho \"$@\" >> " + (dir_ / "calls.txt").string() +
                "\nfor last; do :; done\ncase \"$last\" in *merge.sbatch) echo 78;; "
                "*) echo '77;cluster';; esac\n");
  fs::permissions(fake, fs::perms::owner_all);
  SlurmOptions o = Options();
  o.sbatch = fake.string();
  const SlurmSubmission s = SubmitSlurm(o);
  EXPECT_EQ(s.array_job_id, "77");
  EXPECT_EQ(s.merge_job_id, "78");
  const std::string calls = ReadBytes(dir_ / "calls.txt");
  EXPECT_THAT(calls, HasSubstr("--parsable " + s.generate_script + "\n"));
  EXPECT_THAT(calls, HasSubstr("--parsable --dependency=afterok:77 " + s.merge_script + "\n"));
}

// ---- A real single-node cluster on loopback --------------------------------------------------

// Brings up loopback in this process's (new) network namespace, plus 127.0.0.2: glibc's
// getaddrinfo(AI_ADDRCONFIG), which Slurm uses, finds no IPv4 at all while 127.0.0.1 is the only
// address.
bool SetUpLoopback() {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return false;
  bool ok = true;
  auto up = [&](const char* name) {
    ifreq request{};
    std::strncpy(request.ifr_name, name, IFNAMSIZ - 1);
    if (ioctl(fd, SIOCGIFFLAGS, &request) < 0) return false;
    request.ifr_flags |= IFF_UP | IFF_RUNNING;
    return ioctl(fd, SIOCSIFFLAGS, &request) == 0;
  };
  ok &= up("lo");
  ifreq alias{};
  std::strncpy(alias.ifr_name, "lo:1", IFNAMSIZ - 1);
  auto* address = reinterpret_cast<sockaddr_in*>(&alias.ifr_addr);
  address->sin_family = AF_INET;
  inet_pton(AF_INET, "127.0.0.2", &address->sin_addr);
  ok &= ioctl(fd, SIOCSIFADDR, &alias) == 0;
  inet_pton(AF_INET, "255.0.0.0", &address->sin_addr);
  ok &= ioctl(fd, SIOCSIFNETMASK, &alias) == 0;
  ok &= up("lo:1");
  close(fd);
  return ok;
}

pid_t StartDaemon(const std::vector<std::string>& argv, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int out = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(out, 1);
    dup2(out, 2);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  return pid;
}

std::string Output(const std::string& command) {
  std::string text;
  if (FILE* pipe = popen((command + " 2>/dev/null").c_str(), "r")) {
    char buffer[256];
    while (std::fgets(buffer, sizeof(buffer), pipe)) text += buffer;
    pclose(pipe);
  }
  return text;
}

// munged + slurmctld + slurmd in a temporary directory of a private network namespace, stopped
// by their PIDs.
class SlurmCluster {
 public:
  static std::string Unavailable() {
    if (geteuid() != 0) return "needs root (SlurmUser=root, a private network namespace)";
    for (const char* binary : {"/usr/sbin/munged",
                               "/usr/sbin/slurmctld",
                               "/usr/sbin/slurmd",
                               "/usr/bin/sbatch",
                               "/usr/bin/squeue",
                               "/usr/bin/sinfo"}) {
      if (!fs::exists(binary)) return std::string(binary) + " not installed (slurm-wlm, munge)";
    }
    return "";
  }

  // slurmd 22.05 initialises its cgroup plugin whatever the task and proctrack plugins, and fails
  // when /sys/fs/cgroup holds neither cgroup2 nor a v1 tree with a "systemd" hierarchy (a chroot,
  // some containers). Then this process gets a private mount namespace with an empty v1 tree:
  // nothing outside the test sees it, and no cgroup is used (proctrack/linuxproc, task/none).
  static constexpr const char* kNoCgroupTree =
      "no cgroup file system for slurmd and no private mount namespace to give it one: ";
  static std::string EnsureCgroupMountForSlurmd() {
    constexpr long kCgroup2Magic = 0x63677270, kCgroupMagic = 0x27e0eb, kTmpfsMagic = 0x01021994;
    struct statfs root {};
    struct statfs named {};
    if (statfs("/sys/fs/cgroup", &root) == 0) {
      if (static_cast<long>(root.f_type) == kCgroup2Magic) return "";
      if (static_cast<long>(root.f_type) == kTmpfsMagic &&
          statfs("/sys/fs/cgroup/systemd", &named) == 0 &&
          static_cast<long>(named.f_type) == kCgroupMagic) {
        return "";
      }
    }
    // Mounts must not propagate back to the machine: make the copied tree private, from "/" or,
    // in a chroot whose root is not a mount point, from "/sys".
    if (unshare(CLONE_NEWNS) != 0 ||
        (mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0 &&
         mount(nullptr, "/sys", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0)) {
      return std::string(kNoCgroupTree) + std::strerror(errno);
    }
    if (mount("celestim-cgroup", "/sys/fs/cgroup", "tmpfs", 0, "mode=755") != 0 ||
        (mkdir("/sys/fs/cgroup/systemd", 0755) != 0 && errno != EEXIST) ||
        mount("cgroup", "/sys/fs/cgroup/systemd", "cgroup", 0, "none,name=systemd") != 0) {
      return "cannot mount a cgroup tree for slurmd: " + std::string(std::strerror(errno));
    }
    return "";
  }

  std::string Start(const fs::path& dir) {
    if (unshare(CLONE_NEWNET) != 0)
      return "unshare(CLONE_NEWNET) failed: " + std::string(std::strerror(errno));
    if (const std::string problem = EnsureCgroupMountForSlurmd(); !problem.empty()) return problem;
    if (!SetUpLoopback()) return "cannot configure loopback in the network namespace";
    const fs::path munge = dir / "munge";
    fs::create_directories(munge);
    fs::create_directories(dir / "state");
    fs::create_directories(dir / "spool");
    // Others need to reach the socket (munged checks), not to read the key.
    fs::permissions(munge, fs::perms::owner_all | fs::perms::group_exec | fs::perms::others_exec);
    std::string key(1024, '\0');
    std::ifstream("/dev/urandom", std::ios::binary).read(key.data(), key.size());
    WriteText(munge / "munge.key", key);
    fs::permissions(munge / "munge.key", fs::perms::owner_read | fs::perms::owner_write);
    const std::string socket = (munge / "munge.socket").string();
    pids_.push_back(StartDaemon({"/usr/sbin/munged",
                                 "-F",
                                 "--force",
                                 "--socket=" + socket,
                                 "--key-file=" + (munge / "munge.key").string(),
                                 "--pid-file=" + (munge / "munged.pid").string(),
                                 "--log-file=" + (munge / "munged.log").string(),
                                 "--seed-file=" + (munge / "seed").string()},
                                munge / "munged.out"));
    const std::string d = dir.string();
    const std::string conf = d + "/slurm.conf";
    WriteText(
        conf,
        "ClusterName=celestim\nSlurmctldHost=localhost(127.0.0.1)\nSlurmctldPort=16817\n"
        "SlurmdPort=16818\nAuthType=auth/munge\nAuthInfo=socket=" +
            socket +
            "\nCredType=cred/munge\nSlurmUser=root\nSlurmdUser=root\n"
            "StateSaveLocation=" +
            d + "/state\nSlurmdSpoolDir=" + d +
            "/spool\n"
            "SlurmctldPidFile=" +
            d + "/slurmctld.pid\nSlurmdPidFile=" + d +
            "/slurmd.pid\n"
            "SlurmctldLogFile=" +
            d + "/slurmctld.log\nSlurmdLogFile=" + d +
            "/slurmd.log\n"
            "ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n"
            "JobAcctGatherType=jobacct_gather/none\nAccountingStorageType=accounting_storage/none\n"
            "SelectType=select/cons_tres\nSelectTypeParameters=CR_Core\nSchedulerType=sched/"
            "builtin\n"
            "MpiDefault=none\nReturnToService=2\nMailProg=/bin/true\n"
            "NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN\n"
            "PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP\n");
    setenv("SLURM_CONF", conf.c_str(), 1);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    pids_.push_back(StartDaemon({"/usr/sbin/slurmctld", "-D", "-f", conf}, dir / "slurmctld.out"));
    pids_.push_back(
        StartDaemon({"/usr/sbin/slurmd", "-D", "-N", "localhost", "-f", conf}, dir / "slurmd.out"));
    for (int attempt = 0; attempt < 100; ++attempt) {
      if (Output("timeout 5 /usr/bin/sinfo -h -o %T").find("idle") != std::string::npos) return "";
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return "the node did not become idle in 20 s (see " + d + "/slurmctld.log)";
  }

  ~SlurmCluster() {
    // slurmd, slurmctld, then munged (the others authenticate through it).
    for (auto it = pids_.rbegin(); it != pids_.rend(); ++it) {
      kill(*it, SIGTERM);
      int status = 0;
      for (int wait = 0; wait < 50 && waitpid(*it, &status, WNOHANG) == 0; ++wait)
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (waitpid(*it, &status, WNOHANG) == 0) {
        kill(*it, SIGKILL);
        waitpid(*it, &status, 0);
      }
    }
    unsetenv("SLURM_CONF");
  }

 private:
  std::vector<pid_t> pids_;
};

TEST_F(DatasetSlurm, FourShardArrayOnALoopbackClusterMergesAndVerifies) {
  const std::string unavailable = SlurmCluster::Unavailable();
  if (!unavailable.empty()) {
    CELESTIM_SKIP_UNLESS_REQUIRED("CELESTIM_REQUIRE_SLURM", "Slurm cluster: " << unavailable);
  }
  const SlurmOptions o = Options();
  // A short directory: munged's socket path must fit in 108 bytes.
  std::string cluster_dir = (fs::temp_directory_path() / "celestim-slurm-XXXXXX").string();
  ASSERT_NE(mkdtemp(cluster_dir.data()), nullptr);
  SlurmCluster cluster;
  const std::string failure = cluster.Start(cluster_dir);
  // slurmd 22.05 cannot run at all without a cgroup file system: a machine that has none and
  // cannot give this process one (a chroot whose /sys cannot be made private) cannot host it.
  if (failure.rfind(SlurmCluster::kNoCgroupTree, 0) == 0) {
    CELESTIM_SKIP_UNLESS_REQUIRED("CELESTIM_REQUIRE_SLURM", failure);
  }
  ASSERT_TRUE(failure.empty()) << failure;

  const std::string command = std::string(CELESTIM_BINARY) + " dataset slurm " + o.dataset_file +
                              " -o " + o.output_dir +
                              " --shards 4 --cpus-per-task 1 --partition debug";
  ASSERT_EQ(std::system((command + " > " + (dir_ / "submit.txt").string() + " 2>&1").c_str()), 0)
      << ReadBytes(dir_ / "submit.txt");
  // A deadline, not a wait: about 10 s alone, but 50 s were not enough beside the rest of the
  // suite on two cores.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(150);
  while (std::chrono::steady_clock::now() < deadline &&
         !Output("timeout 5 /usr/bin/squeue -h").empty())
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  ASSERT_TRUE(Output("timeout 5 /usr/bin/squeue -h").empty()) << "jobs still queued after 150 s";
  ASSERT_TRUE(fs::exists(fs::path(o.output_dir) / "manifest.jsonl"))
      << "the merge job did not run: " << ReadBytes(dir_ / "submit.txt");
  // Four array elements ran one shard each; the merge job merged and verified.
  std::size_t shard_logs = 0, merge_logs = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(o.output_dir) / "slurm" / "logs")) {
    const std::string name = entry.path().filename().string();
    shard_logs += name.starts_with("generate-");
    if (name.starts_with("merge-")) {
      ++merge_logs;
      EXPECT_THAT(ReadBytes(entry.path()), HasSubstr("verified (identical bytes)"));
    }
  }
  EXPECT_EQ(shard_logs, 4u);
  EXPECT_EQ(merge_logs, 1u);
  EXPECT_TRUE(VerifyDataset({o.output_dir, 2, 0, 2}).Ok());
  // The cluster's dataset is the local single run's.
  GenerateShard(LoadDatasetConfig(o.dataset_file), dir_ / "local");
  ExpectSameTrees(dir_ / "local", o.output_dir);
  if (!HasFailure()) fs::remove_all(cluster_dir);
}

}  // namespace
}  // namespace celestim
