//! # fmu-misuse: the FMI 2.0 misuse suite for packaged FMUs
//!
//! ```text
//! fmu-misuse [--jobs N] [--timeout SECONDS] [--only TEXT] [--verbose] A.fmu [B.fmu ...]
//! fmu-misuse --list A.fmu [B.fmu ...]
//! fmu-misuse lifecycles [--count N] [--steps K] A.fmu ...   (for valgrind: raw FMI calls)
//! fmu-misuse importer [--opens M] [--count N] [--steps K] A.fmu ...   (for valgrind: importer)
//! ```
//!
//! Each archive is opened as an importer opens it (`importer::Fmu::open`: safe unzip,
//! `modelDescription.xml`, `dlopen`, the 34 functions resolved by name). The cases are generated
//! from the model description (no value reference is hard-coded) and each runs in its own child
//! process — this program again, with `--case NAME` — so that a crash, an abort or a hang of the
//! FMU is a failed case with its signal, not the end of the suite. With several FMUs, each is
//! also the "other" FMU of the next (foreign components, states and serialised states).
//!
//! A case passes when the child exits 0 after printing `PASS` and nothing else reached its
//! stdout or stderr (an FMU must not write to the importer's streams). Output: one line per
//! failing case with the reason, and per FMU the line `misuse <FMU>: N passed, M failed`; the
//! exit status is non-zero if any case failed.

#![warn(clippy::undocumented_unsafe_blocks)]

mod calls;
mod cases;
mod harness;
mod lifecycle;

use std::collections::{HashSet, VecDeque};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

use harness::Target;

const USAGE: &str = "usage: fmu-misuse [--jobs N] [--timeout SECONDS] [--only TEXT] [--verbose] [--list] FMU...\n       fmu-misuse lifecycles [--count N] [--steps K] FMU...\n       fmu-misuse importer [--opens M] [--count N] [--steps K] FMU...";

struct Options {
    jobs: usize,
    timeout: Duration,
    only: Option<String>,
    verbose: bool,
    list: bool,
    count: usize,
    steps: usize,
    opens: usize,
    fmus: Vec<PathBuf>,
}

fn parse(args: &[String]) -> Result<Options, String> {
    let mut o = Options {
        jobs: std::thread::available_parallelism().map_or(2, |n| n.get()),
        timeout: Duration::from_secs(120),
        only: None,
        verbose: false,
        list: false,
        count: 1000,
        steps: 10,
        opens: 10,
        fmus: Vec::new(),
    };
    let mut it = args.iter();
    let num = |flag: &str, v: Option<&String>| -> Result<usize, String> {
        v.ok_or(format!("{flag} needs a value"))?
            .parse::<usize>()
            .map_err(|_| format!("{flag}: not a whole number"))
    };
    while let Some(a) = it.next() {
        match a.as_str() {
            "--jobs" => o.jobs = num("--jobs", it.next())?.max(1),
            "--timeout" => o.timeout = Duration::from_secs(num("--timeout", it.next())? as u64),
            "--count" => o.count = num("--count", it.next())?,
            "--steps" => o.steps = num("--steps", it.next())?,
            "--opens" => o.opens = num("--opens", it.next())?,
            "--only" => o.only = Some(it.next().ok_or("--only needs a value")?.clone()),
            "--verbose" => o.verbose = true,
            "--list" => o.list = true,
            "-h" | "--help" => return Err(USAGE.into()),
            s if s.starts_with('-') => return Err(format!("unknown option {s}\n{USAGE}")),
            s => o.fmus.push(PathBuf::from(s)),
        }
    }
    if o.fmus.is_empty() {
        return Err(format!("no FMU given\n{USAGE}"));
    }
    Ok(o)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("--case") => return child(&args[1..]),
        Some("lifecycles") => parse(&args[1..]).and_then(|o| drivers(&o, false)),
        Some("importer") => parse(&args[1..]).and_then(|o| drivers(&o, true)),
        _ => parse(&args).and_then(|o| suite(&o)),
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("fmu-misuse: {e}");
            ExitCode::from(2)
        }
    }
}

fn drivers(o: &Options, importer: bool) -> Result<bool, String> {
    for p in &o.fmus {
        let line = if importer {
            lifecycle::importer_lifecycles(p, o.opens, o.count, o.steps)?
        } else {
            lifecycle::raw_lifecycles(p, o.count, o.steps)?
        };
        println!("{line}");
    }
    Ok(true)
}

// ----- the parent ------------------------------------------------------------------------------

struct Pending {
    index: usize,
    child: Child,
    started: Instant,
    out: PathBuf,
    err: PathBuf,
}

fn suite(o: &Options) -> Result<bool, String> {
    let started = Instant::now();
    let targets = o
        .fmus
        .iter()
        .map(|p| Target::open(p))
        .collect::<Result<Vec<_>, _>>()?;
    let exe = std::env::current_exe().map_err(|e| format!("own executable: {e}"))?;
    let scratch = std::env::temp_dir().join(format!("fmu-misuse-{}", std::process::id()));
    fs::create_dir_all(&scratch).map_err(|e| format!("{}: {e}", scratch.display()))?;
    let (mut passed_all, mut failed_all) = (0usize, 0usize);
    for (k, t) in targets.iter().enumerate() {
        let other = (targets.len() > 1).then(|| &targets[(k + 1) % targets.len()]);
        let cases = cases::all(t, other);
        let mut seen = HashSet::new();
        for c in &cases {
            if !seen.insert(c.name.as_str()) {
                return Err(format!("duplicate case name {}", c.name));
            }
        }
        let selected: Vec<&cases::Case> = cases
            .iter()
            .filter(|c| o.only.as_ref().is_none_or(|s| c.name.contains(s.as_str())))
            .collect();
        if o.list {
            for c in &selected {
                println!("{} {}: {}", t.name, c.name, c.spec);
            }
            continue;
        }
        let t0 = Instant::now();
        let results = run_children(o, &exe, &scratch, t, other, &selected);
        let mut failed = 0;
        for (c, r) in selected.iter().zip(&results) {
            match r {
                Ok(ms) => {
                    if o.verbose {
                        println!("ok   {} {} ({ms} ms)", t.name, c.name);
                    }
                }
                Err(reason) => {
                    failed += 1;
                    println!("FAIL {} {}: {reason}", t.name, c.name);
                }
            }
        }
        let passed = results.len() - failed;
        println!(
            "misuse {}: {passed} passed, {failed} failed ({:.1} s)",
            t.name,
            t0.elapsed().as_secs_f64()
        );
        passed_all += passed;
        failed_all += failed;
    }
    let _ = fs::remove_dir_all(&scratch);
    if !o.list && targets.len() > 1 {
        println!(
            "misuse total: {passed_all} passed, {failed_all} failed ({:.1} s)",
            started.elapsed().as_secs_f64()
        );
    }
    Ok(failed_all == 0)
}

/// Runs every case in a child process, `o.jobs` at a time; per case `Ok(milliseconds)` or the
/// reason it failed.
fn run_children(
    o: &Options,
    exe: &Path,
    scratch: &Path,
    t: &Target,
    other: Option<&Target>,
    cases: &[&cases::Case],
) -> Vec<Result<u128, String>> {
    let mut results: Vec<Option<Result<u128, String>>> = (0..cases.len()).map(|_| None).collect();
    let mut queue: VecDeque<usize> = (0..cases.len()).collect();
    let mut running: Vec<Pending> = Vec::new();
    while !queue.is_empty() || !running.is_empty() {
        while running.len() < o.jobs {
            let Some(index) = queue.pop_front() else {
                break;
            };
            let out = scratch.join(format!("{}-{index}.out", t.name));
            let err = scratch.join(format!("{}-{index}.err", t.name));
            let spawned = (|| -> std::io::Result<Child> {
                let mut cmd = Command::new(exe);
                cmd.arg("--case").arg(&cases[index].name).arg(t.directory());
                if let Some(other) = other {
                    cmd.arg(other.directory());
                }
                cmd.stdin(Stdio::null())
                    .stdout(fs::File::create(&out)?)
                    .stderr(fs::File::create(&err)?)
                    .spawn()
            })();
            match spawned {
                Ok(child) => running.push(Pending {
                    index,
                    child,
                    started: Instant::now(),
                    out,
                    err,
                }),
                Err(e) => results[index] = Some(Err(format!("cannot start the child: {e}"))),
            }
        }
        let mut still = Vec::new();
        for mut p in running.drain(..) {
            match p.child.try_wait() {
                Ok(Some(status)) => {
                    let ms = p.started.elapsed().as_millis();
                    results[p.index] = Some(judge(status, &p.out, &p.err).map(|()| ms));
                    let _ = fs::remove_file(&p.out);
                    let _ = fs::remove_file(&p.err);
                }
                Ok(None) if p.started.elapsed() > o.timeout => {
                    let _ = p.child.kill();
                    let _ = p.child.wait();
                    results[p.index] = Some(Err(format!(
                        "timed out after {} s (a hang in the FMU)",
                        o.timeout.as_secs()
                    )));
                }
                Ok(None) => still.push(p),
                Err(e) => results[p.index] = Some(Err(format!("waiting for the child: {e}"))),
            }
        }
        running = still;
        std::thread::sleep(Duration::from_millis(2));
    }
    results
        .into_iter()
        .map(|r| r.unwrap_or_else(|| Err("not run".into())))
        .collect()
}

fn signal_name(sig: i32) -> &'static str {
    match sig {
        4 => "SIGILL",
        6 => "SIGABRT",
        7 => "SIGBUS",
        8 => "SIGFPE",
        9 => "SIGKILL",
        11 => "SIGSEGV",
        _ => "signal",
    }
}

fn tail(text: &str) -> String {
    let t = text.trim();
    let n = t.chars().count();
    if n > 600 {
        format!("…{}", t.chars().skip(n - 600).collect::<String>())
    } else {
        t.to_string()
    }
}

fn judge(status: std::process::ExitStatus, out: &Path, err: &Path) -> Result<(), String> {
    use std::os::unix::process::ExitStatusExt;
    let stdout = String::from_utf8_lossy(&fs::read(out).unwrap_or_default()).into_owned();
    let stderr = String::from_utf8_lossy(&fs::read(err).unwrap_or_default()).into_owned();
    if let Some(sig) = status.signal() {
        return Err(format!(
            "crashed: {} ({sig}){}",
            signal_name(sig),
            if stderr.trim().is_empty() {
                String::new()
            } else {
                format!("; stderr: {}", tail(&stderr))
            }
        ));
    }
    let last = stdout.lines().last().unwrap_or("").to_string();
    let extra_out = stdout.lines().count() > 1;
    match status.code() {
        Some(0) if last == "PASS" && !extra_out && stderr.is_empty() => Ok(()),
        Some(0) | Some(1) if extra_out || !stderr.is_empty() => Err(format!(
            "{}; the FMU wrote to stdout/stderr: {}",
            if last == "PASS" {
                "passed".to_string()
            } else {
                last.trim_start_matches("FAIL: ").to_string()
            },
            tail(&format!(
                "{}{}",
                stdout.lines().rev().skip(1).collect::<Vec<_>>().join("\n"),
                stderr
            ))
        )),
        Some(1) => Err(last.trim_start_matches("FAIL: ").to_string()),
        Some(code) => Err(format!(
            "the child exited with status {code}: {}",
            tail(&format!("{stdout}{stderr}"))
        )),
        None => Err("the child ended without a status".into()),
    }
}

// ----- the child -------------------------------------------------------------------------------

/// Caps the child's address space, so that an FMU allocating without bound (e.g. reading a
/// device as a file) fails its case instead of exhausting the machine's memory.
fn limit_memory() {
    const LIMIT: libc::rlim_t = 3 << 30;
    let lim = libc::rlimit {
        rlim_cur: LIMIT,
        rlim_max: LIMIT,
    };
    // SAFETY: setrlimit with a valid struct; lowering a limit of the own process is always allowed.
    unsafe {
        libc::setrlimit(libc::RLIMIT_AS, &lim);
    }
}

/// The most resident memory a case may use (the suite's own needs are a few tens of MiB).
const PEAK_RSS_LIMIT_MIB: i64 = 512;

/// A case whose process grew beyond [`PEAK_RSS_LIMIT_MIB`] fails: an FMU that allocates without
/// bound on a bad argument would exhaust the importer's memory.
fn peak_memory_ok() -> Result<(), String> {
    // SAFETY: getrusage fills the zeroed struct it is given.
    let usage = unsafe {
        let mut u: libc::rusage = std::mem::zeroed();
        libc::getrusage(libc::RUSAGE_SELF, &mut u);
        u
    };
    let mib = usage.ru_maxrss / 1024;
    if mib > PEAK_RSS_LIMIT_MIB {
        return Err(format!(
            "the case used {mib} MiB of memory (limit {PEAK_RSS_LIMIT_MIB} MiB): an allocation without bound"
        ));
    }
    Ok(())
}

fn child(args: &[String]) -> ExitCode {
    limit_memory();
    // The suite's own panics become a FAIL line (not default-hook noise on stderr).
    std::panic::set_hook(Box::new(|_| {}));
    let (Some(name), Some(dir)) = (args.first(), args.get(1)) else {
        println!("FAIL: usage: --case NAME DIR [OTHER_DIR]");
        return ExitCode::FAILURE;
    };
    let outcome = std::panic::catch_unwind(|| -> Result<(), String> {
        let t = Target::open(Path::new(dir))?;
        let other = args
            .get(2)
            .map(|d| Target::open(Path::new(d)))
            .transpose()?;
        let all = cases::all(&t, other.as_ref());
        let case = all
            .iter()
            .find(|c| &c.name == name)
            .ok_or_else(|| format!("no case named {name}"))?;
        (case.run)(&cases::Ctx {
            t: &t,
            other: other.as_ref(),
        })
    });
    let outcome = outcome.map(|r| r.and_then(|()| peak_memory_ok()));
    match outcome {
        Ok(Ok(())) => {
            println!("PASS");
            ExitCode::SUCCESS
        }
        Ok(Err(reason)) => {
            println!("FAIL: {}", reason.replace('\n', " "));
            ExitCode::FAILURE
        }
        Err(payload) => {
            let text = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "?".into());
            println!("FAIL: panic in the suite: {text}");
            ExitCode::FAILURE
        }
    }
}
