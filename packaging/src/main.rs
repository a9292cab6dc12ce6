//! `cascade-fmu`: the command line of the project (`DESIGN.md` §4).
//!
//! Exit status 0 on success; otherwise non-zero with a one-line cause on stderr.

use clap::{Parser, Subcommand};
use design::{Config, DispatchTable};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use packaging::{cosim, fmu, replay, say, simulate, sweep};

#[derive(Parser)]
#[command(
    name = "cascade-fmu",
    version,
    about = "Optimal decentralised economic sharing for cascaded DG inverters: design, FMUs, simulation"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Optimal economic dispatch of the configured DGs at one load.
    Dispatch {
        /// Microgrid configuration (TOML), e.g. examples/paper.toml.
        #[arg(long)]
        config: PathBuf,
        /// Total active load, W.
        #[arg(long, allow_negative_numbers = true)]
        load: f64,
        /// Print JSON: {"lambda", "p", "total_cost", ...}.
        #[arg(long)]
        json: bool,
    },
    /// Package the FMUs for a configuration: DIR/DgController.fmu.
    Build {
        #[arg(long)]
        config: PathBuf,
        #[arg(long)]
        out: PathBuf,
    },
    /// Run one DG's control law over a measurement sequence (CSV `t_s,I_a,P_w,Q_var`): the
    /// same computation as DgController.fmu in phasor fidelity.
    Replay {
        #[arg(long)]
        config: PathBuf,
        /// DG position in the string, 1-based.
        #[arg(long)]
        dg: usize,
        #[arg(long)]
        input: PathBuf,
        #[arg(long)]
        out: PathBuf,
        /// Proportional sharing instead of the optimal scheme.
        #[arg(long)]
        proportional: bool,
    },
    /// The paper's Cases 1 and 2 with the built-in paper configuration, into DIR.
    Demo {
        #[arg(long)]
        out: PathBuf,
    },
    /// Simulate a scenario: DIR/results.csv, DIR/summary.json and figures.
    Simulate {
        #[arg(long)]
        config: PathBuf,
        #[arg(long)]
        scenario: PathBuf,
        #[arg(long, value_enum, default_value = "optimal")]
        scheme: SchemeArg,
        #[arg(long, value_enum, default_value = "phasor")]
        fidelity: FidelityArg,
        #[arg(long)]
        out: PathBuf,
        /// native: the crates in-process; fmu: co-simulation of the packaged FMUs with our
        /// Gauss-Seidel master (same numbers).
        #[arg(long, value_enum, default_value = "native")]
        engine: EngineArg,
        /// With --engine fmu: use the FMUs in this folder instead of building them into OUT/fmus.
        #[arg(long)]
        fmus: Option<PathBuf>,
    },
    /// The variable pages of both FMUs (the same as their documentation/index.html).
    Docs {
        #[arg(long)]
        config: PathBuf,
        #[arg(long)]
        out: PathBuf,
    },
    /// Small-signal stability: eigenvalues along a sweep of the load resistance (Ω) or of
    /// w_c (rad/s, at a 12 Ω load), as JSON and root-locus plots.
    Stability {
        #[arg(long)]
        config: PathBuf,
        #[arg(long, value_parser = ["load", "wc"])]
        sweep: String,
        /// Start of the sweep (default: the paper's, 18 Ω or 80π rad/s).
        #[arg(long, allow_negative_numbers = true)]
        from: Option<f64>,
        /// End of the sweep (default: the paper's, 6 Ω or 120π rad/s).
        #[arg(long, allow_negative_numbers = true)]
        to: Option<f64>,
        /// Number of points, both ends included.
        #[arg(long, default_value_t = 13)]
        steps: usize,
        /// paper: eqs. 21-26 as corrected; full: numerical linearisation of the closed loop.
        #[arg(long, default_value = "paper", value_parser = ["paper", "full"])]
        model: String,
        #[arg(long, default_value = "optimal", value_parser = ["optimal", "proportional"])]
        scheme: String,
        /// Take the DGs' filters as lossless (R_f = R_d = 0), as the paper's eqs. 3-7 do.
        #[arg(long)]
        lossless: bool,
        /// Print the sweep as JSON on stdout.
        #[arg(long)]
        json: bool,
        /// Write stability_<sweep>.json and the root-locus SVGs into this folder.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Measured costs and their references: controller step (f32, f64), network step per
    /// fidelity and n, fmi2DoStep + fmi2GetReal of each FMU and of a C reference FMU through
    /// our importer, Case 1 real-time factors (co-simulation and native), the Python/SciPy
    /// closed loop (--python), eigenvalues for 3, 100, 1000 DGs; JSON with the targets.
    Bench {
        /// Print JSON (the only output format).
        #[arg(long)]
        json: bool,
        /// A short smoke run.
        #[arg(long)]
        quick: bool,
        /// Use the FMUs in this folder instead of building them into a temporary one.
        #[arg(long)]
        fmus: Option<PathBuf>,
        /// A Python with NumPy and SciPy: also time the same closed loop written in Python
        /// (benches/python/phasor_closed_loop.py) and compare its results with ours.
        #[arg(long)]
        python: Option<PathBuf>,
        /// Write the scaling plot (network step cost against n, log-log) to this SVG file.
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Run only these parts (comma-separated): controller, network, fmu, cosim, python,
        /// stability.
        #[arg(long, value_delimiter = ',')]
        only: Vec<String>,
    },
    /// A grid of scenarios (loads x h x w_c x cost sets), each one constant load simulated
    /// natively, in parallel: OUT/sweep.csv (one row per scenario), OUT/sweep_summary.svg,
    /// OUT/plan.json and OUT/tables/ (the same scenarios as FMU parameter values).
    Sweep {
        #[arg(long)]
        config: PathBuf,
        /// Loads, comma-separated: P or P:Q (W, var; the series R-L load drawing it at the
        /// rated voltage), or Rohm (a resistance), e.g. 683:185,1350:366 or 18ohm,12ohm.
        #[arg(long)]
        load: String,
        /// Frequency gains h (Hz/p.u.), comma-separated (default: the configuration's).
        #[arg(long)]
        h: Option<String>,
        /// Filter cut-offs w_c (rad/s), comma-separated; `100pi` is 100π (default: the
        /// configuration's).
        #[arg(long = "w-c")]
        w_c: Option<String>,
        /// Cost sets, comma-separated: TOML files `cost = [{ a = .. }, ..]` (one per DG), or
        /// `config` for the configuration's own (default: config).
        #[arg(long)]
        costs: Option<String>,
        /// Length of every run, s.
        #[arg(long, default_value_t = 10.0)]
        t_end: f64,
        /// Step, s (default 1/12800 s, as a scenario's).
        #[arg(long, default_value_t = 1.0 / 12_800.0)]
        dt: f64,
        #[arg(long, value_enum, default_value = "optimal")]
        scheme: SchemeArg,
        #[arg(long, value_enum, default_value = "phasor")]
        fidelity: FidelityArg,
        /// Threads (default: all cores).
        #[arg(long)]
        jobs: Option<usize>,
        /// Write only plan.json and tables/ (the scenarios for another master), run nothing.
        #[arg(long)]
        plan_only: bool,
        #[arg(long)]
        out: PathBuf,
    },
    /// The dispatch table g_i(I) the controllers use, as JSON.
    Table {
        #[arg(long)]
        config: PathBuf,
        /// Write to this file instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum SchemeArg {
    Optimal,
    Proportional,
}

#[derive(Clone, Copy, PartialEq, clap::ValueEnum)]
enum EngineArg {
    Native,
    Fmu,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum FidelityArg {
    Phasor,
    Emt,
}

impl SchemeArg {
    fn kind(self) -> sim::SchemeKind {
        match self {
            SchemeArg::Optimal => sim::SchemeKind::Optimal,
            SchemeArg::Proportional => sim::SchemeKind::Proportional,
        }
    }
}

impl FidelityArg {
    fn kind(self) -> sim::Fidelity {
        match self {
            FidelityArg::Phasor => sim::Fidelity::Phasor,
            FidelityArg::Emt => sim::Fidelity::Emt,
        }
    }
}

/// A failure: one line for stderr.
struct Failure(String);

impl<E: std::fmt::Display> From<E> for Failure {
    fn from(e: E) -> Self {
        Failure(e.to_string())
    }
}

fn load_config(path: &Path) -> Result<Config, Failure> {
    Config::from_file(path).map_err(|e| Failure(format!("config {}: {e}", path.display())))
}

fn dispatch(config: &Path, load: f64, as_json: bool) -> Result<(), Failure> {
    let cfg = load_config(config)?;
    let problem = cfg.problem()?;
    let d = problem.solve(load)?;
    let names: Vec<&str> = cfg.dg.iter().map(|u| u.name.as_str()).collect();
    let at_limit: Vec<Option<&str>> = problem
        .units()
        .iter()
        .zip(&d.p_w)
        .map(|(u, &p)| {
            if p <= u.p_min_w {
                Some("min")
            } else if p >= u.p_max_w {
                Some("max")
            } else {
                None
            }
        })
        .collect();
    if as_json {
        let v = json!({
            "lambda": d.lambda,
            "p": d.p_w,
            "total_cost": d.total_cost,
            "p_load": d.p_load_w,
            "names": names,
            "at_limit": at_limit,
        });
        say!("{v}");
    } else {
        say!(
            "economic dispatch of {} W: λ = {} per W, total cost {}",
            d.p_load_w,
            d.lambda,
            d.total_cost
        );
        for ((name, p), lim) in names.iter().zip(&d.p_w).zip(&at_limit) {
            let note = lim.map_or(String::new(), |l| format!("  (at p_{l})"));
            say!("  {name:>10}  {p:>14.6} W{note}");
        }
    }
    Ok(())
}

fn table(config: &Path, out: Option<&Path>) -> Result<(), Failure> {
    let cfg = load_config(config)?;
    let t: DispatchTable = cfg.table()?;
    let text = t.to_json();
    match out {
        Some(p) => std::fs::write(p, text + "\n")
            .map_err(|e| Failure(format!("cannot write {}: {e}", p.display())))?,
        None => say!("{text}"),
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn sweep(
    config: &Path,
    load: &str,
    h: Option<&str>,
    w_c: Option<&str>,
    costs: Option<&str>,
    opts: sweep::RunOptions,
    jobs: Option<usize>,
    plan_only: bool,
    out: &Path,
) -> Result<(), Failure> {
    let cfg = load_config(config)?;
    let grid = sweep::Grid {
        loads: sweep::parse_loads(load)?,
        h: h.map_or(Ok(vec![]), |s| sweep::parse_numbers(s, "--h"))?,
        w_c: w_c.map_or(Ok(vec![]), |s| sweep::parse_numbers(s, "--w-c"))?,
        costs: costs.map_or(Ok(vec![]), sweep::parse_cost_sets)?,
    };
    if !(opts.t_end_s.is_finite() && opts.t_end_s > 0.0) {
        return Err(Failure(format!("--t-end {} must be > 0", opts.t_end_s)));
    }
    if !(opts.dt_s.is_finite() && opts.dt_s > 0.0 && opts.dt_s <= opts.t_end_s) {
        return Err(Failure(format!("--dt {} must be in (0, t_end]", opts.dt_s)));
    }
    let points = sweep::expand(&cfg, &grid, &opts)?;
    let rows = if plan_only {
        None
    } else {
        let jobs = jobs
            .or_else(|| std::thread::available_parallelism().ok().map(|n| n.get()))
            .unwrap_or(1);
        let pb = simulate::progress_bar(&format!("sweep, {jobs} threads"));
        pb.set_length(points.len() as u64);
        let r = sweep::run_all(&points, &opts, jobs, &|done| pb.set_position(done as u64));
        pb.finish_and_clear();
        Some(r?)
    };
    for p in sweep::write(out, &points, &opts, rows.as_deref())? {
        say!("{}", p.display());
    }
    Ok(())
}

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Sweep {
            config,
            load,
            h,
            w_c,
            costs,
            t_end,
            dt,
            scheme,
            fidelity,
            jobs,
            plan_only,
            out,
        } => sweep(
            &config,
            &load,
            h.as_deref(),
            w_c.as_deref(),
            costs.as_deref(),
            sweep::RunOptions {
                t_end_s: t_end,
                dt_s: dt,
                scheme: scheme.kind(),
                fidelity: fidelity.kind(),
            },
            jobs,
            plan_only,
            &out,
        ),
        Command::Dispatch { config, load, json } => dispatch(&config, load, json),
        Command::Table { config, out } => table(&config, out.as_deref()),
        Command::Docs { config, out } => {
            let cfg = load_config(&config)?;
            std::fs::create_dir_all(&out)
                .map_err(|e| Failure(format!("cannot create {}: {e}", out.display())))?;
            for (name, html) in [
                ("DgController.html", fmu::dg_controller_doc(&cfg)?),
                ("CascadedNetwork.html", fmu::cascaded_network_doc(&cfg)?),
            ] {
                let p = out.join(name);
                fmu::write_atomically(&p, html.as_bytes())?;
                say!("{}", p.display());
            }
            Ok(())
        }
        Command::Stability {
            config,
            sweep,
            from,
            to,
            steps,
            model,
            scheme,
            lossless,
            json,
            out,
        } => {
            let cfg = load_config(&config)?;
            let res = stability::stability_command(
                &cfg, &sweep, from, to, steps, &model, &scheme, lossless,
            )?;
            if let Some(dir) = &out {
                for p in packaging::plots::stability::write_sweep(&res, dir)? {
                    if !json {
                        say!("{}", p.display());
                    }
                }
            }
            if json {
                say!("{}", res.to_json());
            }
            let missing = res.points.iter().filter(|p| !p.equilibrium).count();
            if missing > 0 {
                eprintln!(
                    "warning: {missing} of {} points have no synchronous equilibrium (see their `error`); the paper's eqs. 3-7 assume lossless filters: try --lossless",
                    res.points.len()
                );
            }
            Ok(())
        }
        Command::Bench {
            json: _,
            quick,
            fmus,
            python,
            plot,
            only,
        } => {
            if let Some(bad) = only
                .iter()
                .find(|o| !packaging::bench::SECTIONS.contains(&o.as_str()))
            {
                return Err(Failure(format!(
                    "--only: unknown part \"{bad}\" (known: {})",
                    packaging::bench::SECTIONS.join(", ")
                )));
            }
            if plot.is_some() && !only.is_empty() && !only.iter().any(|o| o == "network") {
                return Err(Failure(
                    "--plot needs the network part (--only network)".into(),
                ));
            }
            let cfg = design::Config::from_toml_str(simulate::PAPER_CONFIG)?;
            // Scratch: the FMUs (without --fmus), the C reference FMU, the Python script.
            let tmp =
                std::env::temp_dir().join(format!("cascade-fmu-bench-{}", std::process::id()));
            let dir = match &fmus {
                Some(d) => d.clone(),
                None => {
                    let d = tmp.join("fmus");
                    fmu::build_all(&cfg, &d)?;
                    d
                }
            };
            let opts = packaging::bench::Options {
                quick,
                fmus: dir,
                python,
                plot,
                only,
                work: tmp.clone(),
                command: std::env::args().collect::<Vec<_>>().join(" "),
            };
            let v = packaging::bench::bench(&cfg, &opts);
            let _ = std::fs::remove_dir_all(&tmp);
            say!("{}", serde_json::to_string_pretty(&v?).unwrap_or_default());
            Ok(())
        }
        Command::Demo { out } => Ok(simulate::demo(&out)?),
        Command::Simulate {
            config,
            scenario,
            scheme,
            fidelity,
            out,
            engine,
            fmus,
        } => {
            let cfg = load_config(&config)?;
            let sc = sim::Scenario::from_file(&scenario)
                .map_err(|e| Failure(format!("scenario {}: {e}", scenario.display())))?;
            let plant = sim::Plant::new(cfg)?;
            let r = if engine == EngineArg::Fmu {
                let dir = match fmus {
                    Some(d) => d,
                    None => {
                        let d = out.join("fmus");
                        fmu::build_all(&plant.cfg, &d)?;
                        d
                    }
                };
                let pb = simulate::progress_bar(&format!(
                    "fmu {} {}",
                    scheme.kind().name(),
                    fidelity.kind().name()
                ));
                let r = cosim::run(
                    &dir,
                    &plant,
                    &sc,
                    scheme.kind(),
                    fidelity.kind(),
                    &mut |x| pb.set_position((1000.0 * x) as u64),
                );
                pb.finish_and_clear();
                r?
            } else {
                simulate::run(&plant, &sc, scheme.kind(), fidelity.kind())?
            };
            for f in simulate::write_run(&out, &plant, &sc, &r, scheme.kind(), fidelity.kind())? {
                say!("{f}");
            }
            Ok(())
        }
        Command::Replay {
            config,
            dg,
            input,
            out,
            proportional,
        } => {
            let cfg = load_config(&config)?;
            let text = std::fs::read_to_string(&input)
                .map_err(|e| Failure(format!("cannot read {}: {e}", input.display())))?;
            let csv = replay::replay(&cfg, dg, proportional, &text)?;
            fmu::write_atomically(&out, csv.as_bytes())?;
            Ok(())
        }
        Command::Build { config, out } => {
            let cfg = load_config(&config)?;
            for p in fmu::build_all(&cfg, &out)? {
                say!("{}", p.display());
            }
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) if !e.use_stderr() => {
            // --help and --version
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            let text = e.to_string();
            let first = text.lines().next().unwrap_or("bad arguments");
            eprintln!("{first} (see cascade-fmu --help)");
            return ExitCode::from(2);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure(msg)) => {
            eprintln!("error: {}", msg.replace('\n', " "));
            ExitCode::FAILURE
        }
    }
}
