//! The README's Slurm recipe on a real one-node Slurm: the job array of `atlas.sh` and the
//! merge job of `merge.sh` (both read from README.md, only the array size, the shard count,
//! `--cpus-per-task` and the grid scaled down), one task requeued mid-run; the merged files are
//! byte for byte those of the unsharded run. A task cancelled for good leaves its shard
//! incomplete, and `prv merge` refuses, naming the missing points.
//!
//! The test installs Debian's `slurm-wlm` when it is missing (as root, with apt-get), writes a
//! minimal configuration under its temporary folder, and starts munged, slurmctld and slurmd
//! for one node on the loopback host as its children; a guard cancels the jobs and stops the
//! daemons by their process ids when the test ends, also when it fails. Where Slurm cannot be
//! installed or the test does not run as root, it says why on standard error and passes.
#![cfg(target_os = "linux")]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const PRV: &str = env!("CARGO_BIN_EXE_prv");
const README: &str = include_str!("../../../README.md");
/// The daemons and clients the test needs.
const SLURM_PROGRAMS: [&str; 8] = [
    "munged",
    "slurmctld",
    "slurmd",
    "sbatch",
    "scontrol",
    "squeue",
    "scancel",
    "sinfo",
];
/// The scaled-down grid: 24 × 24 points in 3 shards of 192.
const SHARDS: usize = 3;
const GRID_N: usize = 24;
const STEM: &str = "safety_map_zeta_0.3";
/// Everything the test waits for must be done by then (from the start of the daemons).
const BUDGET: Duration = Duration::from_secs(240);

/// Says why the test does not run, past the test harness's capture (CI prints it).
fn skip(reason: &str) {
    let _ = writeln!(std::io::stderr(), "slurm test skipped: {reason}");
}

/// Where Debian installs the program, if it is installed.
fn program(name: &str) -> Option<PathBuf> {
    [
        "/usr/sbin",
        "/usr/bin",
        "/sbin",
        "/bin",
        "/usr/local/sbin",
        "/usr/local/bin",
    ]
    .iter()
    .map(|d| Path::new(d).join(name))
    .find(|p| p.exists())
}

fn on_path(name: &str) -> bool {
    program(name).is_some()
}

/// Installs `slurm-wlm` from Debian's packages if a program is missing; why not, if it cannot.
fn ensure_slurm() -> Result<(), String> {
    if SLURM_PROGRAMS.iter().all(|p| on_path(p)) {
        return Ok(());
    }
    // SAFETY: geteuid has no preconditions.
    if unsafe { libc::geteuid() } != 0 {
        return Err("Slurm is not installed and the test is not root".into());
    }
    let apt = |args: &[&str]| {
        Command::new("apt-get")
            .args(args)
            .env("DEBIAN_FRONTEND", "noninteractive")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success())
    };
    if !apt(&["install", "-y", "-qq", "slurm-wlm"]) {
        apt(&["update", "-qq"]);
        apt(&["install", "-y", "-qq", "slurm-wlm"]);
    }
    match SLURM_PROGRAMS.iter().find(|p| !on_path(p)) {
        None => Ok(()),
        Some(p) => Err(format!(
            "`{p}` is missing after `apt-get install slurm-wlm`"
        )),
    }
}

/// The fenced block after the README's `<!-- slurm-test: NAME -->` marker.
fn readme_script(name: &str) -> String {
    let marker = format!("<!-- slurm-test: {name} -->");
    let after = &README[README.find(&marker).expect("the README marks the script")..];
    let body = &after[after.find("```bash\n").expect("a bash block") + 8..];
    body[..body.find("```").expect("the block ends")].to_string()
}

/// `text` with `from` replaced by `to`, where `from` occurs exactly once.
fn scaled(text: &str, from: &str, to: &str) -> String {
    assert_eq!(
        text.matches(from).count(),
        1,
        "`{from}` once in the README's script"
    );
    text.replace(from, to)
}

/// The README's `atlas.sh` scaled down to the test's node.
fn atlas_script() -> String {
    let s = readme_script("atlas.sh");
    let s = scaled(&s, "--array=1-32", &format!("--array=1-{SHARDS}"));
    let s = scaled(&s, "N=32", &format!("N={SHARDS}"));
    let s = scaled(&s, "--cpus-per-task=8", "--cpus-per-task=1");
    let s = scaled(&s, "--q 0.5:12:400", &format!("--q 0.5:12:{GRID_N}"));
    scaled(&s, "--beta 0.1:15:400", &format!("--beta 0.1:15:{GRID_N}"))
}

fn free_port() -> u16 {
    let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    l.local_addr().unwrap().port()
}

fn memory_mib() -> u64 {
    let info = std::fs::read_to_string("/proc/meminfo").unwrap();
    let kib: u64 = info
        .lines()
        .find_map(|l| l.strip_prefix("MemTotal:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap();
    kib / 1024
}

/// A one-node Slurm: its configuration and its daemons, stopped by pid when dropped.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    daemons: Vec<(&'static str, Child)>,
    started: Instant,
}

impl Cluster {
    fn start(dir: &Path) -> Cluster {
        for d in ["munge", "state", "spool", "log"] {
            std::fs::create_dir_all(dir.join(d)).unwrap();
        }
        let munge = dir.join("munge");
        set_mode(&munge, 0o700);
        let key = munge.join("munge.key");
        let mut bytes = vec![0u8; 128];
        use std::io::Read;
        std::fs::File::open("/dev/urandom")
            .unwrap()
            .read_exact(&mut bytes)
            .unwrap();
        std::fs::write(&key, &bytes).unwrap();
        set_mode(&key, 0o400);
        let conf = dir.join("slurm.conf");
        std::fs::write(&conf, slurm_conf(dir)).unwrap();
        let mut c = Cluster {
            dir: dir.to_path_buf(),
            conf,
            daemons: Vec::new(),
            started: Instant::now(),
        };
        let socket = munge.join("munge.socket");
        let p = |n: &str| munge.join(n).display().to_string();
        c.spawn(
            "munged",
            &[
                "-F",
                "-f",
                &format!("--socket={}", socket.display()),
                &format!("--key-file={}", key.display()),
                &format!("--log-file={}", p("munged.log")),
                &format!("--pid-file={}", p("munged.pid")),
                &format!("--seed-file={}", p("munged.seed")),
            ],
        );
        c.wait_for("munged's socket", || socket.exists());
        let conf = c.conf.display().to_string();
        c.spawn("slurmctld", &["-D", "-f", &conf]);
        c.wait_for("slurmctld", || {
            c.slurm("scontrol", &["ping"])
                .is_ok_and(|o| o.contains("UP"))
        });
        c.spawn("slurmd", &["-D", "-f", &conf, "-N", "localhost"]);
        c.wait_for("the node to be idle", || {
            c.slurm("sinfo", &["-h", "-o", "%t"])
                .is_ok_and(|o| o.trim() == "idle")
        });
        c
    }

    fn spawn(&mut self, name: &'static str, args: &[&str]) {
        let log = std::fs::File::create(self.dir.join("log").join(format!("{name}.out"))).unwrap();
        let child = Command::new(program(name).unwrap())
            .args(args)
            .env("SLURM_CONF", &self.conf)
            .stdin(Stdio::null())
            .stdout(log.try_clone().unwrap())
            .stderr(log)
            .spawn()
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        self.daemons.push((name, child));
    }

    /// A Slurm client's standard output, or its standard error if it failed.
    fn slurm(&self, client: &str, args: &[&str]) -> Result<String, String> {
        let o = Command::new(program(client).ok_or(format!("no `{client}`"))?)
            .args(args)
            .env("SLURM_CONF", &self.conf)
            .output()
            .map_err(|e| e.to_string())?;
        if o.status.success() {
            Ok(String::from_utf8_lossy(&o.stdout).into_owned())
        } else {
            Err(String::from_utf8_lossy(&o.stderr).into_owned())
        }
    }

    /// Submits a batch script written into `work` with the environment of the job: `prv` on
    /// the PATH; the job id.
    fn submit(&self, work: &Path, name: &str, script: &str, extra: &[&str]) -> String {
        std::fs::write(work.join(name), script).unwrap();
        let bin = Path::new(PRV).parent().unwrap();
        let path = format!(
            "{}:{}",
            bin.display(),
            std::env::var("PATH").unwrap_or_default()
        );
        let o = Command::new(program("sbatch").unwrap())
            .arg("--parsable")
            .args(extra)
            .arg(name)
            .current_dir(work)
            .env("SLURM_CONF", &self.conf)
            .env("PATH", path)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "sbatch: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        String::from_utf8_lossy(&o.stdout).trim().to_string()
    }

    /// The `JobState` of one job (or array task `ID_K`).
    fn state(&self, job: &str) -> String {
        self.field(job, "JobState")
    }

    fn field(&self, job: &str, name: &str) -> String {
        let text = self
            .slurm("scontrol", &["show", "job", "-o", job])
            .unwrap_or_default();
        let key = format!("{name}=");
        text.split_whitespace()
            .find_map(|w| w.strip_prefix(&key))
            .unwrap_or("")
            .to_string()
    }

    /// Whether the job (all tasks of an array) has left the queue.
    fn finished(&self, job: &str) -> bool {
        self.slurm("squeue", &["-h", "-j", job])
            .is_ok_and(|o| o.trim().is_empty())
    }

    fn wait_for(&self, what: &str, mut done: impl FnMut() -> bool) {
        while !done() {
            if self.started.elapsed() > BUDGET {
                panic!("timed out waiting for {what}\n{}", self.logs());
            }
            std::thread::sleep(Duration::from_millis(200));
        }
    }

    /// The tail of every daemon's log (for a failure's message).
    fn logs(&self) -> String {
        let mut s = String::new();
        for (name, _) in &self.daemons {
            let text = std::fs::read_to_string(self.dir.join("log").join(format!("{name}.out")))
                .unwrap_or_default();
            let tail: Vec<&str> = text.lines().rev().take(15).collect();
            s += &format!(
                "--- {name}\n{}\n",
                tail.into_iter().rev().collect::<Vec<_>>().join("\n")
            );
        }
        s
    }
}

impl Drop for Cluster {
    /// Cancels every job of this cluster, waits for them to leave the node, then stops the
    /// daemons by their process ids (SIGTERM, SIGKILL after 10 s) and reaps them.
    fn drop(&mut self) {
        if let Ok(jobs) = self.slurm("squeue", &["-h", "-o", "%A"]) {
            for j in jobs.split_whitespace() {
                let _ = self.slurm("scancel", &[j]);
            }
            let end = Instant::now() + Duration::from_secs(20);
            while Instant::now() < end
                && !self
                    .slurm("squeue", &["-h"])
                    .is_ok_and(|o| o.trim().is_empty())
            {
                std::thread::sleep(Duration::from_millis(200));
            }
        }
        for (_, child) in self.daemons.iter_mut().rev() {
            let pid = child.id() as libc::pid_t;
            // SAFETY: `pid` is our child, not yet reaped.
            unsafe { libc::kill(pid, libc::SIGTERM) };
            let end = Instant::now() + Duration::from_secs(10);
            while matches!(child.try_wait(), Ok(None)) {
                if Instant::now() > end {
                    let _ = child.kill();
                    let _ = child.wait();
                    break;
                }
                std::thread::sleep(Duration::from_millis(50));
            }
        }
    }
}

fn set_mode(p: &Path, mode: u32) {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(p, std::fs::Permissions::from_mode(mode)).unwrap();
}

/// The configuration of one node on the loopback host, with every file under `dir`.
fn slurm_conf(dir: &Path) -> String {
    let d = |n: &str| dir.join(n).display().to_string();
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!(
        "ClusterName=prvtest\n\
         SlurmctldHost=localhost(127.0.0.1)\n\
         SlurmUser=root\n\
         SlurmdUser=root\n\
         SlurmctldPort={}\n\
         SlurmdPort={}\n\
         AuthType=auth/munge\n\
         CredType=cred/munge\n\
         AuthInfo=socket={}\n\
         StateSaveLocation={}\n\
         SlurmdSpoolDir={}\n\
         SlurmctldPidFile={}\n\
         SlurmdPidFile={}\n\
         SlurmctldLogFile={}\n\
         SlurmdLogFile={}\n\
         ProctrackType=proctrack/linuxproc\n\
         TaskPlugin=task/none\n\
         MpiDefault=none\n\
         MailProg=/bin/true\n\
         JobAcctGatherType=jobacct_gather/none\n\
         AccountingStorageType=accounting_storage/none\n\
         SelectType=select/cons_tres\n\
         SelectTypeParameters=CR_CPU\n\
         ReturnToService=2\n\
         KillWait=2\n\
         MinJobAge=600\n\
         SchedulerParameters=sched_interval=1\n\
         NodeName=localhost NodeAddr=127.0.0.1 CPUs={cpus} RealMemory={} State=UNKNOWN\n\
         PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP\n",
        free_port(),
        free_port(),
        d("munge/munge.socket"),
        d("state"),
        d("spool"),
        d("slurmctld.pid"),
        d("slurmd.pid"),
        d("log/slurmctld.log"),
        d("log/slurmd.log"),
        memory_mib() * 9 / 10,
    )
}

fn run_prv(args: &[String], cwd: &Path) -> Output {
    Command::new(PRV)
        .args(args)
        .current_dir(cwd)
        .output()
        .unwrap()
}

/// Shard K's checkpoint under `work`.
fn checkpoint(work: &Path, k: usize) -> PathBuf {
    work.join(format!("atlas/shard-{k}"))
        .join(format!("{STEM}.shard-{k}-of-{SHARDS}.checkpoint.jsonl"))
}

/// The point indices recorded (whole lines) in a checkpoint.
fn recorded(path: &Path) -> Vec<usize> {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    text.split_inclusive('\n')
        .filter(|l| l.ends_with('\n') && l.contains("\"record\":\"point\""))
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter_map(|v| v["index"].as_u64().map(|i| i as usize))
        .collect()
}

/// Waits until task K of `array` runs and its checkpoint holds at least `points` points.
fn wait_mid_run(c: &Cluster, work: &Path, array: &str, k: usize, points: usize) -> usize {
    let task = format!("{array}_{k}");
    let mut seen = 0;
    c.wait_for(&format!("task {task} to record {points} points"), || {
        seen = recorded(&checkpoint(work, k)).len();
        c.state(&task) == "RUNNING" && seen >= points
    });
    seen
}

#[test]
fn the_readme_job_array_with_a_requeued_task_merges_to_the_unsharded_files() {
    if let Err(why) = ensure_slurm() {
        return skip(&why);
    }
    let scratch = tempfile::Builder::new()
        .prefix("prv-slurm-test-")
        .tempdir()
        .unwrap();
    let root = scratch.path().to_path_buf();
    let (reference, work, cancelled) = (root.join("ref"), root.join("work"), root.join("cancel"));
    for d in [&reference, &work, &cancelled] {
        std::fs::create_dir_all(d).unwrap();
    }
    // the unsharded run of the same grid and options
    let grid = format!("0.5:12:{GRID_N}");
    let beta = format!("0.1:15:{GRID_N}");
    let single: Vec<String> = [
        "safety-map",
        "--zeta",
        "0.3",
        "--q",
        &grid,
        "--beta",
        &beta,
        "--log-beta",
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([reference.display().to_string()])
    .collect();
    let o = run_prv(&single, &root);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let c = Cluster::start(&root.join("slurm"));
    let owned = GRID_N * GRID_N / SHARDS;
    // the README's array and its merge job; task 2 requeued a quarter of the way in
    let array = c.submit(&work, "atlas.sh", &atlas_script(), &[]);
    let merge_job = c.submit(
        &work,
        "merge.sh",
        &readme_script("merge.sh"),
        &[&format!("--dependency=afterok:{array}")],
    );
    let at_requeue = wait_mid_run(&c, &work, &array, 2, owned / 4);
    let task2 = format!("{array}_2");
    c.slurm("scontrol", &["requeue", &task2]).unwrap();
    c.wait_for("the requeued task to wait", || c.state(&task2) == "PENDING");
    // slurmd revokes the credential of the killed instance with a time stamp of whole seconds
    // and kills a new instance whose credential is not newer ("Job credential revoked"): the
    // release waits until a second has passed on the clock (Slurm's own requeue waits longer)
    let requeued = std::time::SystemTime::now();
    c.wait_for("a second after the requeue", || {
        requeued
            .elapsed()
            .is_ok_and(|e| e > Duration::from_millis(2100))
    });
    c.slurm(
        "scontrol",
        &["update", &format!("JobId={task2}"), "StartTime=now"],
    )
    .unwrap();
    c.wait_for("the merge job", || {
        assert_ne!(
            c.state(&task2),
            "FAILED",
            "the requeued task failed\n{}",
            c.logs()
        );
        c.state(&merge_job) == "COMPLETED" || c.finished(&merge_job)
    });
    assert_eq!(c.state(&merge_job), "COMPLETED", "{}", c.logs());
    assert_eq!(c.field(&task2, "Restarts"), "1", "task 2 ran twice");
    assert!(
        at_requeue < owned,
        "requeued mid-run: {at_requeue} of {owned} points"
    );
    let mut points = recorded(&checkpoint(&work, 2));
    points.sort_unstable();
    points.dedup();
    assert_eq!(points.len(), owned, "every point of shard 2 once");
    for ext in ["csv", "json", "png", "svg"] {
        let a = std::fs::read(reference.join(format!("{STEM}.{ext}"))).unwrap();
        let b = std::fs::read(work.join("atlas/merged").join(format!("{STEM}.{ext}"))).unwrap();
        assert!(!a.is_empty());
        assert!(
            a == b,
            "{ext}: the merged atlas differs from the unsharded run"
        );
    }

    // task 2 cancelled for good: its shard stays incomplete and the merge names what is missing
    let array = c.submit(&cancelled, "atlas.sh", &atlas_script(), &[]);
    wait_mid_run(&c, &cancelled, &array, 2, 1);
    c.slurm("scancel", &[&format!("{array}_2")]).unwrap();
    c.wait_for("the cancelled array", || c.finished(&array));
    let done = recorded(&checkpoint(&cancelled, 2));
    assert!(
        done.len() < owned,
        "cancelled mid-run: {} of {owned}",
        done.len()
    );
    let first_missing = (1..GRID_N * GRID_N)
        .step_by(SHARDS)
        .find(|i| !done.contains(i))
        .unwrap();
    let shards: Vec<String> = (1..=SHARDS)
        .map(|k| {
            cancelled
                .join(format!("atlas/shard-{k}"))
                .display()
                .to_string()
        })
        .collect();
    let merge: Vec<String> = ["merge".to_string()]
        .into_iter()
        .chain(shards)
        .chain(["--out".into(), "atlas/merged".into()])
        .collect();
    let o = run_prv(&merge, &cancelled);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    let missing = owned - done.len();
    assert!(
        err.contains(&format!("shard 2/{SHARDS}: {missing} of {owned}"))
            && err.contains(&format!("first missing points: {first_missing}")),
        "{err}"
    );
    assert!(!cancelled
        .join("atlas/merged")
        .join(format!("{STEM}.csv"))
        .exists());
    drop(c);
}
