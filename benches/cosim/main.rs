//! The benchmark suite of issue 6 (see BENCHMARKS.md for how to read it): closed-loop
//! throughput through the master, the same loop with the models called directly, the
//! master against fmpy, the cost of each doStep and of the FNN alone, and the sweep
//! scaling. `tools/bench` runs it with the fmpy side; alone:
//!
//! ```sh
//! cargo bench --bench cosim -- [--fmpy target/bench/fmpy.txt] [--out target/bench/results.md] [--only SECTION]
//! ```
//!
//! Why a hand-made harness and not criterion: the quantities are whole closed-loop runs
//! (0.1-10 s each) and ratios between them measured in the same process, printed side by
//! side; criterion's per-function sampling adds minutes and no insight here. Each figure
//! is the median of several repetitions, with the min and max printed so the spread shows.
//!
//! Without `--bench` (that is, under `cargo test`, the target has `test = true`) every
//! measurement runs once on a short stop time: a smoke test that the bench still builds
//! and runs; no timing is checked anywhere.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;

use fmi2_export::{Causality, Model, Store, Values};
use robot_models::fnn::{Fnn, FnnConfig, LoopSignals};
use robot_models::registry::{self, ModelVisitor, ShippedFmu};
use robot_models::rng::SplitMix64;
use tunnel_cosim::direct::DirectSystem;
use tunnel_cosim::fmi2::Instance;
use tunnel_cosim::fmu::Fmu;
use tunnel_cosim::master::{CsvResults, Options, Simulation};
use tunnel_cosim::ssp::SystemSpec;

mod report;
mod soak;
use report::{Figure, Report};

/// How long and how often: the full run for BENCHMARKS.md, or one short smoke iteration.
#[derive(Clone, Copy)]
struct Plan {
    /// Stop time of the throughput runs at 10 ms and at 1 ms.
    stop_10ms: f64,
    stop_1ms: f64,
    repetitions: usize,
    /// Steps of each per-doStep measurement.
    micro_steps: usize,
    /// Communication steps of the soak run (issue 24).
    soak_steps: usize,
}

const FULL: Plan = Plan {
    stop_10ms: 900.0,
    stop_1ms: 300.0,
    repetitions: 5,
    micro_steps: 20_000,
    soak_steps: 10_000_000,
};
const SMOKE: Plan = Plan {
    stop_10ms: 2.0,
    stop_1ms: 0.2,
    repetitions: 1,
    micro_steps: 50,
    soak_steps: 2_000,
};

fn root() -> PathBuf {
    tunnel_cosim::workspace_root()
}

fn scenario(name: &str) -> SystemSpec {
    let p = root().join("scenarios").join(format!("{name}.ssp"));
    assert!(
        p.is_file(),
        "{} is missing: run `cargo run --release -p fmu-pack` (tools/bench does)",
        p.display()
    );
    SystemSpec::load(&p).expect("scenario loads")
}

/// Wall seconds of `reps` runs of `f`, each after a fresh `setup` (untimed).
fn time_runs<S>(reps: usize, setup: impl FnMut() -> S, run: impl FnMut(S)) -> Vec<f64> {
    time_runs_with_cpu(reps, setup, run).0
}

/// CPU seconds of the whole process, every thread (the CSV writer's included).
fn process_cpu_seconds() -> f64 {
    #[cfg(unix)]
    {
        let mut t = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: `t` is a writable timespec on the stack, all clock_gettime writes; the
        // clock id is a constant the kernel knows (an unknown one would only fail).
        let ok = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut t) };
        assert_eq!(ok, 0, "clock_gettime(CLOCK_PROCESS_CPUTIME_ID)");
        t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
    }
    #[cfg(not(unix))]
    f64::NAN
}

/// The wall seconds of each run, as [`time_runs`], and its process CPU seconds.
fn time_runs_with_cpu<S>(
    reps: usize,
    mut setup: impl FnMut() -> S,
    mut run: impl FnMut(S),
) -> (Vec<f64>, Vec<f64>) {
    (0..reps)
        .map(|_| {
            let s = setup();
            // The CPU clock is read outside the wall-timed span.
            let c0 = process_cpu_seconds();
            let t0 = Instant::now();
            run(s);
            let wall = t0.elapsed().as_secs_f64();
            (wall, process_cpu_seconds() - c0)
        })
        .unzip()
}

fn options(step: f64, stop: f64) -> Options {
    Options {
        step_size: Some(step),
        stop_time: Some(stop),
        ..Options::default()
    }
}

/// Item 1 and 2: master with and without CSV, and the direct loop, on keypoints.
fn closed_loop(plan: Plan, report: &mut Report, csv_dir: &Path) {
    let spec = scenario("keypoints");
    // The plant as it was before issue 15 (RK4 in 1 ms substeps, 40 ODE evaluations per
    // 10 ms step), against the shipped Dormand-Prince plant in the same run.
    let mut rk4 = spec.clone();
    rk4.override_parameter("robot.integrator=rk4").unwrap();
    for (spec, step, stop, label) in [
        (&spec, 0.01, plan.stop_10ms, "10 ms"),
        (&spec, 0.001, plan.stop_1ms, "1 ms"),
        (
            &rk4,
            0.01,
            plan.stop_10ms,
            "10 ms, robot.integrator = rk4 (the plant before issue 15)",
        ),
    ] {
        let o = options(step, stop);
        let csv_path = csv_dir.join("keypoints.csv");
        // Interleaved, one of each per round, and more rounds than elsewhere: on a
        // shared virtual machine the speed drifts by tens of per cent within a minute,
        // and the recording cost is the difference of two such figures.
        let (mut master, mut master_cpu, mut with_csv, mut with_csv_cpu, mut direct) =
            (vec![], vec![], vec![], vec![], vec![]);
        for _ in 0..plan.repetitions * 2 + 1 {
            let (wall, cpu) = time_runs_with_cpu(
                1,
                || Simulation::new(spec, &o).unwrap(),
                |mut sim| {
                    sim.run(|_, v| {
                        black_box(v);
                        Ok(())
                    })
                    .unwrap();
                },
            );
            master.extend(wall);
            master_cpu.extend(cpu);
            let (wall, cpu) = time_runs_with_cpu(
                1,
                || Simulation::new(spec, &o).unwrap(),
                |mut sim| {
                    let mut csv = CsvResults::create(&csv_path, sim.column_names()).unwrap();
                    sim.run(|t, v| csv.row(t, v)).unwrap();
                    csv.finish().unwrap();
                },
            );
            with_csv.extend(wall);
            with_csv_cpu.extend(cpu);
            direct.extend(time_runs(
                1,
                || DirectSystem::new(spec, &o).unwrap(),
                |mut d| {
                    d.run(|_, v| {
                        black_box(v);
                    })
                    .unwrap();
                },
            ));
        }
        let setup = time_runs(
            plan.repetitions,
            || (),
            |_| drop(Simulation::new(spec, &o).unwrap()),
        );
        let steps = (stop / step).round();
        let cpu = (Figure::new(master_cpu), Figure::new(with_csv_cpu));
        report.throughput(
            label,
            stop,
            steps,
            Figure::new(master),
            Figure::new(with_csv),
            cpu,
            Figure::new(direct),
            Figure::new(setup),
        );
    }
}

/// The inputs each component received in the closed loop, step by step, recorded from the
/// direct loop (which the tests hold identical to the FMU run), and its parameters.
struct Trace {
    component: String,
    source: PathBuf,
    parameters: Values,
    input_vrs: Vec<u32>,
    /// `inputs[k]`: the Real inputs before step k.
    inputs: Vec<Vec<f64>>,
}

fn record_traces(spec: &SystemSpec, step: f64, steps: usize) -> Vec<Trace> {
    let mut d = DirectSystem::new(spec, &options(step, step * steps as f64)).unwrap();
    let mut traces: Vec<Trace> = spec
        .components
        .iter()
        .enumerate()
        .map(|(u, c)| {
            let values = d.values(u).clone();
            let input_vrs = d
                .variables(u)
                .iter()
                .filter(|v| v.causality == Causality::Input && v.kind.store() == Store::Real)
                .map(|v| v.vr)
                .collect();
            Trace {
                component: c.name.clone(),
                source: c.source.clone(),
                parameters: values,
                input_vrs,
                inputs: Vec::with_capacity(steps),
            }
        })
        .collect();
    for k in 0..steps {
        for (u, t) in traces.iter_mut().enumerate() {
            let v = d.values(u);
            t.inputs
                .push(t.input_vrs.iter().map(|&vr| v.real[vr as usize]).collect());
        }
        d.step_once(k).unwrap();
    }
    traces
}

/// An instance of the trace's FMU alone, with the trace's parameters, initialized.
fn lone_instance(fmu: &Fmu, trace: &Trace, variables: &[fmi2_export::Variable]) -> Instance {
    let mut inst = fmu
        .instantiate(&trace.component, false)
        .and_then(|i| i.into_fmi2())
        .unwrap();
    inst.call("fmi2SetupExperiment", |i| i.setup_experiment(0.0, None))
        .unwrap();
    let p = &trace.parameters;
    for v in variables
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
    {
        let vr = [v.vr];
        let i = v.vr as usize;
        let status = match v.kind.store() {
            Store::Real => inst.set_real(&vr, &[p.real[i]]),
            Store::Integer => inst.set_integer(&vr, &[p.integer[i]]),
            Store::Boolean => inst.set_boolean(&vr, &[p.boolean[i]]),
            Store::String => inst.set_string(&vr, &[&p.string[i]]),
        };
        inst.check("fmi2Set*", status).unwrap();
    }
    inst.call("fmi2EnterInitializationMode", |i| {
        i.enter_initialization_mode()
    })
    .unwrap();
    inst.call("fmi2ExitInitializationMode", |i| {
        i.exit_initialization_mode()
    })
    .unwrap();
    inst
}

/// Item 4: ns per step of each model, directly (`Model::step`) and through its FMU
/// (`fmi2SetReal` of its inputs + `fmi2DoStep`), with the inputs of the closed loop.
fn per_step(plan: Plan, report: &mut Report) {
    let spec = scenario("keypoints");
    let step = 0.01;
    let steps = plan.micro_steps;
    let traces = record_traces(&spec, step, steps);
    for trace in &traces {
        let fmu = Fmu::open(&trace.source).unwrap();
        let identifier = fmu.model_identifier().to_owned();
        let resources = fmu.root().join("resources");
        let mut direct_steps = DirectSteps {
            plan,
            trace,
            step,
            resources: &resources,
        };
        let (direct, variables) = registry::with_fmu(&identifier, &mut direct_steps)
            .unwrap_or_else(|| {
                panic!("{identifier} is not a shipped FMU (robot_models::registry)")
            });
        let fmi = time_runs(
            plan.repetitions,
            || lone_instance(&fmu, trace, variables),
            |mut inst| {
                for (k, inputs) in trace.inputs.iter().enumerate() {
                    inst.set_real(&trace.input_vrs, inputs);
                    let s = inst.do_step(k as f64 * step, step);
                    assert_eq!(s, 0, "{} step {k}", trace.component);
                }
            },
        );
        // One get of every Real output, as the master does after each step.
        let outputs: Vec<u32> = variables
            .iter()
            .filter(|v| v.causality == Causality::Output && v.kind.store() == Store::Real)
            .map(|v| v.vr)
            .collect();
        let mut out = vec![0.0; outputs.len()];
        let get = time_runs(
            plan.repetitions,
            || lone_instance(&fmu, trace, variables),
            |mut inst| {
                for _ in 0..steps {
                    assert_eq!(inst.get_real(black_box(&outputs), &mut out), 0);
                    black_box(&out);
                }
            },
        );
        report.per_step(
            &format!("{} ({identifier})", trace.component),
            steps,
            Figure::new(direct),
            Figure::new(fmi),
            (outputs.len(), Figure::new(get)),
        );
    }
}

/// [`direct_steps`] of the trace's model, with the model's declarations.
struct DirectSteps<'a> {
    plan: Plan,
    trace: &'a Trace,
    step: f64,
    resources: &'a Path,
}

impl ModelVisitor for DirectSteps<'_> {
    type Output = (Vec<f64>, &'static [fmi2_export::Variable]);
    fn apply<M: Model>(&mut self, _: &ShippedFmu) -> Self::Output {
        let times = direct_steps::<M>(self.plan, self.trace, self.step, self.resources);
        (times, M::VARIABLES)
    }
}

fn direct_steps<M: Model>(plan: Plan, trace: &Trace, step: f64, resources: &Path) -> Vec<f64> {
    time_runs(
        plan.repetitions,
        || {
            let mut values = trace.parameters.clone();
            let mut host = fmi2_export::SilentHost {
                resources: Some(resources.to_owned()),
                warnings: Vec::new(),
            };
            let mut model = M::default();
            model.initialize(&mut values, &mut host).unwrap();
            (model, values, host)
        },
        |(mut model, mut values, mut host)| {
            for (k, inputs) in trace.inputs.iter().enumerate() {
                for (&vr, &x) in trace.input_vrs.iter().zip(inputs) {
                    values.real[vr as usize] = x;
                }
                model
                    .step(&mut values, k as f64 * step, step, &mut host)
                    .unwrap();
            }
            black_box(&values);
        },
    )
}

/// Item 4: the FNN's forward pass and learning update alone, on inputs drawn across the
/// input universes (errors and rates of the size the closed loop sees).
fn fnn_alone(plan: Plan, report: &mut Report) {
    let config = FnnConfig {
        learning_rate: 5.0,
        ..FnnConfig::default()
    };
    let n = plan.micro_steps;
    let mut rng = SplitMix64::new(42);
    let universe = config.universe;
    let inputs: Vec<[f64; 6]> = (0..n)
        .map(|_| std::array::from_fn(|i| universe[i] * 0.5 * rng.normal()))
        .collect();
    let loops: Vec<[LoopSignals; 3]> = inputs
        .iter()
        .map(|x| {
            std::array::from_fn(|l| LoopSignals {
                error: x[2 * l],
                integral: x[2 * l],
                derivative: 0.1 * x[2 * l + 1],
                scale: 2.0,
                universe: universe[2 * l],
                weight: 1.0,
            })
        })
        .collect();
    let reference = time_runs(
        plan.repetitions,
        || Fnn::new(config.clone()),
        |mut f| {
            for x in &inputs {
                black_box(robot_models::fnn::reference::forward(&mut f, x));
            }
        },
    );
    let forward = time_runs(
        plan.repetitions,
        || Fnn::new(config.clone()),
        |mut f| {
            for x in &inputs {
                black_box(f.forward(x));
            }
        },
    );
    let both = time_runs(
        plan.repetitions,
        || Fnn::new(config.clone()),
        |mut f| {
            for (x, l) in inputs.iter().zip(&loops) {
                black_box(f.forward(x));
                f.learn(l);
            }
            black_box(&f.weights);
        },
    );
    report.fnn(
        Fnn::new(config.clone()).rules(),
        n,
        Figure::new(reference),
        Figure::new(forward),
        Figure::new(both),
    );
}

/// What a side script measured (tools/bench_fmpy.py, tools/bench_c_loop.py): `key value...` lines.
struct Measured {
    lines: Vec<(String, Vec<String>)>,
}

impl Measured {
    fn read(path: &Path) -> Measured {
        let text = std::fs::read_to_string(path)
            .unwrap_or_else(|e| panic!("{}: {e} (tools/bench writes it)", path.display()));
        let lines = text
            .lines()
            .filter_map(|l| {
                let mut words = l.split_whitespace().map(str::to_owned);
                Some((words.next()?, words.collect()))
            })
            .collect();
        Measured { lines }
    }

    fn words(&self, key: &str) -> &[String] {
        self.lines
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, w)| w.as_slice())
            .unwrap_or_else(|| panic!("the measured side lacks {key}"))
    }

    fn number(&self, key: &str) -> f64 {
        self.words(key)[0].parse().unwrap()
    }

    fn runs(&self, key: &str) -> Figure {
        Figure::new(self.words(key).iter().map(|w| w.parse().unwrap()).collect())
    }

    /// `final component.variable value` lines.
    fn finals(&self) -> impl Iterator<Item = (&str, f64)> {
        self.lines
            .iter()
            .filter(|(k, _)| k == "final")
            .map(|(_, w)| (w[0].as_str(), w[1].parse().unwrap()))
    }
}

/// Item 3: our master on the very runs the fmpy script timed.
fn against_fmpy(plan: Plan, report: &mut Report, fmpy: &Measured) {
    let step = fmpy.number("step");
    let version = fmpy.words("fmpy")[0].clone();

    let (stop, spec) = (fmpy.number("loop.stop"), scenario("keypoints"));
    let o = options(step, stop);
    let mut last = Vec::new();
    let mut names = Vec::new();
    let ours = time_runs(
        plan.repetitions,
        || Simulation::new(&spec, &o).unwrap(),
        |mut sim| {
            names = sim.column_names().to_vec();
            sim.run(|_, v| {
                last.clear();
                last.extend_from_slice(black_box(v));
                Ok(())
            })
            .unwrap();
        },
    );
    // Same FMUs, same coupling, so the same numbers: the largest difference of the final
    // connected outputs (0 means bit-identical).
    let differences: Vec<f64> = fmpy
        .finals()
        .map(|(name, x)| {
            let i = names
                .iter()
                .position(|n| n == name)
                .unwrap_or_else(|| panic!("master has no column {name}"));
            (last[i] - x).abs()
        })
        .collect();
    let agreement = format!(
        "{} outputs compared, max |difference| {:e}",
        differences.len(),
        differences.iter().cloned().fold(0.0, f64::max)
    );
    report.versus(
        &format!("FMU2Slave loop (fmpy {version}), keypoints, run only"),
        stop,
        step,
        fmpy.runs("loop.runs"),
        Figure::new(ours),
        agreement,
    );

    let (stop, spec) = (fmpy.number("ssp.stop"), scenario("straight"));
    let o = Options {
        zero_initial_connectors: true,
        ..options(step, stop)
    };
    let ours = time_runs(
        plan.repetitions,
        || (),
        |_| {
            let mut sim = Simulation::new(&spec, &o).unwrap();
            sim.run(|_, v| {
                black_box(v);
                Ok(())
            })
            .unwrap();
        },
    );
    report.versus(
        &format!("fmpy.ssp.simulate_ssp (fmpy {version}), straight, setup included on both sides"),
        stop,
        step,
        fmpy.runs("ssp.runs"),
        Figure::new(ours),
        "our master with zero initial connectors, as tests/python/test_master.py checks it agrees to 1e-12".into(),
    );
}

/// Item 5: the experiments' E1 (60 runs) and E2 (60 runs) sweeps on a 1-thread and on a
/// 2-thread pool, each once (they take seconds, their spread is small). The smoke run
/// times four one-second runs instead.
fn sweep(full: bool, report: &mut Report) {
    use tunnel_cosim::experiments::{self, run_all, Config, RunSpec};
    let config = |threads| Config {
        scenarios: root().join("scenarios"),
        results: root().join("target/bench/unused"),
        threads,
        step: 0.01,
        seed: 1,
        e6_plants: 0,
        e7_seeds: 0,
        overrides: Vec::new(),
    };
    let smoke: Vec<RunSpec> = (0..4)
        .map(|i| RunSpec {
            label: format!("smoke {i}"),
            scenario: root().join("scenarios/straight.ssp"),
            params: vec![format!("terrain.seed={i}")],
            stop_time: 1.0,
            step: 0.01,
            events: None,
        })
        .collect();
    let mut seconds = Vec::new();
    for threads in [1, 2] {
        let t0 = Instant::now();
        if full {
            black_box(experiments::e1(&config(threads)).unwrap());
            black_box(experiments::e2(&config(threads)).unwrap());
        } else {
            black_box(run_all(&smoke, threads, "smoke").unwrap());
        }
        seconds.push(t0.elapsed().as_secs_f64());
    }
    // What ran, counted from the experiments' own run lists.
    let plan: Vec<RunSpec> = if full {
        experiments::e1_specs(&config(1))
            .into_iter()
            .chain(experiments::e2_specs(&config(1)))
            .collect()
    } else {
        smoke
    };
    let steps: f64 = plan.iter().map(|r| (r.stop_time / r.step).round()).sum();
    report.sweep(plan.len(), steps, seconds[0], seconds[1]);
}

/// Issue 13: keypoints in-process and isolated, and one fmi2GetReal of the robot's
/// outputs repeated (each a round trip when isolated: a get not following a step).
fn isolation(plan: Plan, report: &mut Report) {
    use tunnel_cosim::fmi2::isolated::{Isolation, PIPES_VARIABLE};
    // The bench is not the CLI: the host processes are the CLI built beside it.
    let isolation = Isolation {
        host: PathBuf::from(env!("CARGO_BIN_EXE_tunnel-cosim")),
        call_timeout: None,
        together: false,
    };
    let isolation = &isolation;
    let spec = scenario("keypoints");
    let o = options(0.01, plan.stop_10ms);
    let isolated_options = |together: bool| Options {
        isolation: Some(Isolation {
            together,
            ..isolation.clone()
        }),
        ..o.clone()
    };
    let run = |options: &Options| {
        time_runs(
            1,
            || Simulation::new(&spec, options).unwrap(),
            |mut sim| {
                sim.run(|_, v| {
                    black_box(v);
                    Ok(())
                })
                .unwrap();
            },
        )
    };
    // The transports: shared memory (Linux) and the pipes, chosen by the environment
    // variable the host processes are started under; one host process per instance
    // (`--isolate`) or one for the system (`--isolate=together`).
    struct Transport {
        name: &'static str,
        pipes: bool,
        together: bool,
    }
    let transport = |name, pipes, together| Transport {
        name,
        pipes,
        together,
    };
    let transports: Vec<Transport> = if cfg!(target_os = "linux") {
        vec![
            transport("shared memory, a host per instance", false, false),
            transport("pipes, a host per instance", true, false),
            transport("shared memory, one host (together)", false, true),
            transport("pipes, one host (together)", true, true),
        ]
    } else {
        vec![
            transport("pipes, a host per instance", true, false),
            transport("pipes, one host (together)", true, true),
        ]
    };
    let with_transport = |pipes: bool| {
        if pipes {
            std::env::set_var(PIPES_VARIABLE, "1");
        } else {
            std::env::remove_var(PIPES_VARIABLE);
        }
    };
    // Interleaved, one run of each in turn: the load of this machine drifts within a
    // minute, and the ratio is of runs that met the same load.
    let mut in_process = Vec::new();
    let mut isolated = vec![Vec::new(); transports.len()];
    for _ in 0..plan.repetitions {
        in_process.extend(run(&o));
        for (runs, t) in isolated.iter_mut().zip(&transports) {
            with_transport(t.pipes);
            runs.extend(run(&isolated_options(t.together)));
        }
    }
    let robot = spec
        .components
        .iter()
        .find(|c| c.name == "robot")
        .expect("keypoints has a robot");
    let fmu = Fmu::open(&robot.source).unwrap();
    let outputs: Vec<u32> = fmu
        .description
        .variables()
        .iter()
        .filter(|v| v.causality == tunnel_cosim::fmu::Causality::Output)
        .map(|v| v.value_reference)
        .collect();
    let calls = plan.micro_steps;
    let mut out = vec![0.0; outputs.len()];
    let mut get = |inst: &mut Instance| {
        for _ in 0..calls {
            assert_eq!(inst.get_real(black_box(&outputs), &mut out), 0);
        }
        black_box(&out);
    };
    let initialized = |mut inst: Instance| {
        inst.call("fmi2SetupExperiment", |i| i.setup_experiment(0.0, None))
            .unwrap();
        inst.call("fmi2EnterInitializationMode", |i| {
            i.enter_initialization_mode()
        })
        .unwrap();
        inst.call("fmi2ExitInitializationMode", |i| {
            i.exit_initialization_mode()
        })
        .unwrap();
        inst
    };
    let local = time_runs(
        plan.repetitions,
        || {
            initialized(
                fmu.instantiate("robot", false)
                    .and_then(|i| i.into_fmi2())
                    .unwrap(),
            )
        },
        |mut i| get(&mut i),
    );
    let figures: Vec<(&str, Figure, Figure)> = transports
        .iter()
        .zip(isolated)
        .map(|(t, runs)| {
            with_transport(t.pipes);
            let remote = time_runs(
                plan.repetitions,
                || {
                    let make = || {
                        fmu.instantiate_isolated("robot", false, isolation)
                            .and_then(|i| i.into_fmi2())
                            .unwrap()
                    };
                    initialized(match t.together {
                        true => tunnel_cosim::fmi2::isolated::together(make),
                        false => make(),
                    })
                },
                |mut i| get(&mut i),
            );
            (t.name, Figure::new(runs), Figure::new(remote))
        })
        .collect();
    with_transport(false);
    report.isolation(
        plan.stop_10ms,
        (plan.stop_10ms / 0.01).round(),
        Figure::new(in_process),
        calls,
        Figure::new(local),
        &figures,
    );
}

/// Issue 15: the master on the C loop's system, timed here; the C loop's own times come
/// from tools/bench_c_loop.py (`--c-loop FILE`).
fn against_c_loop(plan: Plan, report: &mut Report, c_loop: &Measured, csv_dir: &Path) {
    let spec =
        SystemSpec::load(Path::new(&c_loop.words("system")[0])).expect("the C loop's system loads");
    let (steps, step) = (c_loop.number("steps"), c_loop.number("step"));
    let steps = if plan.repetitions > 1 {
        steps
    } else {
        steps.min(100.0)
    };
    let o = Options {
        columns: Some(Vec::new()),
        ..options(step, steps * step)
    };
    let master = time_runs(
        plan.repetitions,
        || Simulation::new(&spec, &o).unwrap(),
        |mut sim| {
            sim.run(|_, v| {
                black_box(v);
                Ok(())
            })
            .unwrap();
        },
    );
    let columns: Vec<String> = [
        "vdp.x0",
        "vdp.x1",
        "ft.real_continuous_out",
        "ft.real_discrete_out",
        "ft.integer_out",
        "ft.boolean_out",
    ]
    .map(String::from)
    .to_vec();
    let recorded = Options {
        columns: Some(columns.clone()),
        ..o.clone()
    };
    let csv_path = csv_dir.join("vdp_ft.csv");
    let with_csv = time_runs(
        plan.repetitions,
        || Simulation::new(&spec, &recorded).unwrap(),
        |mut sim| {
            let mut csv = CsvResults::create(&csv_path, sim.column_names()).unwrap();
            sim.run(|t, v| csv.row(t, v)).unwrap();
            csv.finish().unwrap();
        },
    );
    report.c_loop(
        steps,
        columns.len() + 1,
        c_loop.runs("runs"),
        Figure::new(master),
        Figure::new(with_csv),
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let full = args.iter().any(|a| a == "--bench");
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .map(PathBuf::from)
    };
    let plan = if full { FULL } else { SMOKE };
    let out_dir = root().join("target/bench");
    std::fs::create_dir_all(&out_dir).unwrap();
    let mut report = Report::new(full);

    // `--only closed-loop|fmpy|c-loop|per-step|fnn|sweep|isolation|soak`: one section, for profiling.
    let only = args
        .iter()
        .position(|a| a == "--only")
        .and_then(|i| args.get(i + 1))
        .cloned();
    let runs = |section: &str| only.as_deref().is_none_or(|o| o == section);
    if runs("closed-loop") {
        closed_loop(plan, &mut report, &out_dir);
    }
    if runs("fmpy") {
        match value("--fmpy") {
            Some(path) => against_fmpy(plan, &mut report, &Measured::read(&path)),
            None => report.note("3. Master against fmpy", "not measured: run tools/bench (it runs tools/bench_fmpy.py first and passes --fmpy)".into()),
        }
    }
    if runs("c-loop") {
        match value("--c-loop") {
            Some(path) => against_c_loop(plan, &mut report, &Measured::read(&path), &out_dir),
            None => report.note("8. Master overhead against a bare C loop", "not measured: run tools/bench (it runs tools/bench_c_loop.py first and passes --c-loop)".into()),
        }
    }
    if runs("per-step") {
        per_step(plan, &mut report);
    }
    if runs("fnn") {
        fnn_alone(plan, &mut report);
    }
    if runs("sweep") {
        sweep(full, &mut report);
    }
    if runs("isolation") {
        isolation(plan, &mut report);
    }
    if runs("soak") {
        soak::keypoints_steps(plan, &mut report);
    }
    report.print();
    if let Some(out) = value("--out") {
        std::fs::write(&out, report.markdown()).unwrap();
        println!("figures written to {}", out.display());
    }
}
