//! The paper's closed loop (controller + plant + sensors + terrain) coupled through the C
//! ABI of the four FMU binaries, with a fixed-step Jacobi scheme: every FMU steps from the
//! outputs all of them had at the communication point, and initial outputs propagate
//! before the first step. The controller sees the robot through the sensors, the terrain
//! sees its truth, as in the shipped scenarios. The general SSP master builds on the same
//! importer.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use fmi2_export::Model;
use robot_models::{
    fnn_pid_controller::vr as ctrl, registry, sensors::vr as sens, terrain::vr as terr,
    tracked_robot::vr as plant, FnnPidController, Sensors, Terrain, TrackedRobot,
};

use cosim_master::fmi2::{Binary, Instance, InstantiateOptions};
use cosim_master::Error;

/// Where the four FMU binaries and the controller's resources are.
#[derive(Clone)]
pub struct Binaries {
    pub controller: Arc<Binary>,
    pub plant: Arc<Binary>,
    pub terrain: Arc<Binary>,
    pub sensors: Arc<Binary>,
    pub controller_resources: PathBuf,
}

impl Binaries {
    /// The release cdylibs of this workspace, as `cargo run -p fmu-pack` builds them
    /// (their names from [`registry`]).
    pub fn from_target(target_release: &Path, workspace: &Path) -> Result<Binaries, Error> {
        fn load<M: Model>(target_release: &Path) -> Result<Arc<Binary>, Error> {
            let fmu = registry::entry::<M>().expect("the paper's models are all shipped");
            Binary::load(&target_release.join(fmu.host_library())).map(Arc::new)
        }
        Ok(Binaries {
            controller: load::<FnnPidController>(target_release)?,
            plant: load::<TrackedRobot>(target_release)?,
            terrain: load::<Terrain>(target_release)?,
            sensors: load::<Sensors>(target_release)?,
            controller_resources: workspace.join("fmu-model/models/resources/FnnPidController"),
        })
    }
}

#[derive(Clone, Debug)]
pub struct Scenario {
    pub route: String,
    /// 1 none, 2 intermittent, 3 continuous.
    pub interference: i32,
    /// 1 single, 2 complex.
    pub scene: i32,
    pub seed: i32,
    pub amplitude: f64,
    pub fnn_enabled: bool,
    pub stop_time: f64,
    pub step: f64,
    /// Start pose; `None` puts the robot on the route's first point, facing along it.
    pub start: Option<(f64, f64, f64)>,
    /// Real parameters of the controller set before initialisation, by name
    /// (`learning_rate`, `kp0`, ...); empty keeps the declared defaults.
    pub controller_parameters: Vec<(String, f64)>,
    /// The Sensors FMU's parameters; its seed is `seed`, as the shipped scenarios bind it.
    pub sensing: Sensing,
    /// How this loop computes its communication points, to drive the FMUs as other
    /// masters do.
    pub clock: Clock,
}

/// What the Sensors FMU adds to the truth (its parameters, docs/MODEL.md §2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensing {
    /// σ of x and y [m].
    pub position_noise: f64,
    /// σ of θ [rad].
    pub heading_noise: f64,
    /// σ of the track speeds, a fraction of the speed.
    pub speed_noise: f64,
    pub heading_bias: f64,
    /// Age of each measurement [s], whole steps (0: direct feedthrough).
    pub latency: f64,
}

impl Sensing {
    /// The Sensors FMU's declared defaults, which the shipped scenarios use.
    pub fn declared() -> Sensing {
        let d = |name: &str| {
            declared_real::<robot_models::Sensors>(name).expect("Sensors declares its parameters")
        };
        Sensing {
            position_noise: d("position_noise"),
            heading_noise: d("heading_noise"),
            speed_noise: d("speed_noise"),
            heading_bias: d("heading_bias"),
            latency: d("latency"),
        }
    }

    /// The truth itself, at the declared latency (one step at 10 ms: the delay of every
    /// signal through an FMU without feedthrough).
    pub fn exact() -> Sensing {
        Sensing {
            position_noise: 0.0,
            heading_noise: 0.0,
            speed_noise: 0.0,
            heading_bias: 0.0,
            latency: Sensing::declared().latency,
        }
    }
}

/// The time patterns of the masters our FMUs meet (README, "FMI behaviour": Time).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Clock {
    /// `t_k = k·h`, exact to the last bit (ours).
    #[default]
    Exact,
    /// `t += h`, the same number of steps (fmpy).
    Accumulating,
    /// `t += h` while `t < stop`, the last step shortened to land on the stop time, a
    /// sliver of ~1e-13 s where the sum fell short (OMSimulator).
    AccumulatingToStop,
}

impl Clock {
    /// The step to take from the `k`-th point `time`, or `None` at the end of the run.
    fn step(self, k: usize, time: f64, h: f64, stop: f64) -> Option<f64> {
        match self {
            Clock::Exact | Clock::Accumulating => (k < (stop / h).round() as usize).then_some(h),
            Clock::AccumulatingToStop => (time < stop).then(|| h.min(stop - time)),
        }
    }

    fn next(self, k: usize, time: f64, taken: f64, h: f64) -> f64 {
        match self {
            Clock::Exact => (k + 1) as f64 * h,
            Clock::Accumulating | Clock::AccumulatingToStop => time + taken,
        }
    }
}

impl Default for Scenario {
    fn default() -> Self {
        Scenario {
            route: "straight".into(),
            interference: 1,
            scene: 1,
            seed: 1,
            amplitude: 1.0,
            fnn_enabled: true,
            stop_time: 60.0,
            step: 0.01,
            start: None,
            controller_parameters: Vec::new(),
            sensing: Sensing::declared(),
            clock: Clock::Exact,
        }
    }
}

/// One communication point of the closed loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub x: f64,
    pub y: f64,
    pub theta: f64,
    pub v: f64,
    pub u_left: f64,
    pub u_right: f64,
    pub heading_error: f64,
    pub cross_track_error: f64,
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
    pub progress: f64,
    pub finished: bool,
}

fn uri(path: &Path) -> String {
    format!("file://{}", path.display())
}

/// A Real parameter's default from the controller's declarations, for code that must
/// agree with the route the FMU builds (its geometry is rarely bound).
pub fn controller_default(name: &str) -> Result<f64, Error> {
    declared_real::<robot_models::FnnPidController>(name)
}

/// The start value a model declares for its Real variable `name`.
pub fn declared_real<M: fmi2_export::Model>(name: &str) -> Result<f64, Error> {
    M::VARIABLES
        .iter()
        .find(|v| v.name == name)
        .and_then(|v| {
            if let fmi2_export::Start::Real(x) = v.start {
                Some(x)
            } else {
                None
            }
        })
        .ok_or_else(|| Error::Invalid(format!("{} declares no Real {name}", M::INFO.identifier)))
}

/// Runs a scenario until the route is finished or `stop_time`, returning every sample.
pub fn run(b: &Binaries, s: &Scenario) -> Result<Vec<Sample>, Error> {
    let opts = InstantiateOptions {
        resource_uri: Some(uri(&b.controller_resources)),
        ..Default::default()
    };
    let mut c = Instance::instantiate(
        b.controller.clone(),
        "controller",
        &fmi2_export::guid::<robot_models::FnnPidController>(),
        &opts,
    )?;
    let mut p = Instance::instantiate(
        b.plant.clone(),
        "plant",
        &fmi2_export::guid::<robot_models::TrackedRobot>(),
        &InstantiateOptions::default(),
    )?;
    let mut t = Instance::instantiate(
        b.terrain.clone(),
        "terrain",
        &fmi2_export::guid::<robot_models::Terrain>(),
        &InstantiateOptions::default(),
    )?;
    let mut m = Instance::instantiate(
        b.sensors.clone(),
        "sensors",
        &fmi2_export::guid::<robot_models::Sensors>(),
        &InstantiateOptions::default(),
    )?;

    // The start pose comes from the route the controller will build with its default
    // straight_length and arc_radius: read them from its declarations, not a copy.
    let built_in = robot_models::fnn_pid_controller::ROUTES.value_of(&s.route);
    let route = match built_in {
        Some(_) => robot_models::guidance::Route::built_in(
            &s.route,
            controller_default("straight_length")?,
            controller_default("arc_radius")?,
            Some(&b.controller_resources),
        ),
        None => robot_models::guidance::Route::from_file(&s.route, Some(&b.controller_resources)),
    }
    .map_err(Error::Invalid)?;
    let (x0, y0, theta0) =
        s.start
            .unwrap_or((route.points[0].0, route.points[0].1, route.heading(0)));

    for inst in [&mut c, &mut p, &mut m, &mut t] {
        inst.call("fmi2SetupExperiment", |i| {
            i.setup_experiment(0.0, Some(s.stop_time))
        })?;
    }
    match built_in {
        Some(choice) => c.call("fmi2SetInteger", |i| {
            i.set_integer(&[ctrl::ROUTE], &[choice])
        })?,
        None => c.call("fmi2SetString", |i| {
            i.set_string(&[ctrl::ROUTE_FILE], &[&s.route])
        })?,
    };
    c.call("fmi2SetBoolean", |i| {
        i.set_boolean(&[ctrl::FNN_ENABLED], &[s.fnn_enabled])
    })?;
    for (name, value) in &s.controller_parameters {
        let vr = <robot_models::FnnPidController as fmi2_export::Model>::VARIABLES
            .iter()
            .find(|v| {
                v.name == *name
                    && v.causality == fmi2_export::Causality::Parameter
                    && matches!(v.start, fmi2_export::Start::Real(_))
            })
            .map(|v| v.vr)
            .ok_or_else(|| {
                Error::Invalid(format!(
                    "FnnPidController declares no Real parameter {name}"
                ))
            })?;
        c.call("fmi2SetReal", |i| i.set_real(&[vr], &[*value]))?;
    }
    p.call("fmi2SetReal", |i| {
        i.set_real(&[plant::X0, plant::Y0, plant::THETA0], &[x0, y0, theta0])
    })?;
    t.call("fmi2SetInteger", |i| {
        i.set_integer(
            &[terr::INTERFERENCE, terr::SCENE, terr::SEED],
            &[s.interference, s.scene, s.seed],
        )
    })?;
    t.call("fmi2SetReal", |i| {
        i.set_real(&[terr::AMPLITUDE], &[s.amplitude])
    })?;
    let n = &s.sensing;
    m.call("fmi2SetReal", |i| {
        i.set_real(
            &[
                sens::POSITION_NOISE,
                sens::HEADING_NOISE,
                sens::SPEED_NOISE,
                sens::HEADING_BIAS,
                sens::LATENCY,
            ],
            &[
                n.position_noise,
                n.heading_noise,
                n.speed_noise,
                n.heading_bias,
                n.latency,
            ],
        )
    })?;
    m.call("fmi2SetInteger", |i| {
        i.set_integer(&[sens::SEED], &[s.seed])
    })?;
    let mut fmus = Loop { c, p, m, t };
    let mut out = Outputs::default();
    for inst in fmus.all() {
        inst.call("fmi2EnterInitializationMode", |i| {
            i.enter_initialization_mode()
        })?;
    }
    // Initial values in initialization mode, as the master propagates them: three sweeps
    // settle the longest chain, robot → sensors → controller → robot.
    for _ in 0..3 {
        fmus.read(&mut out)?;
        fmus.write(&out)?;
    }
    for inst in fmus.all() {
        inst.call("fmi2ExitInitializationMode", |i| {
            i.exit_initialization_mode()
        })?;
    }

    let mut samples = Vec::with_capacity((s.stop_time / s.step).round() as usize + 1);
    let mut time = 0.0;
    for k in 0.. {
        fmus.read(&mut out)?;
        let (po, co) = (&out.plant, &out.controller);
        samples.push(Sample {
            t: time,
            x: po[0],
            y: po[1],
            theta: po[2],
            v: po[5],
            u_left: co[0],
            u_right: co[1],
            heading_error: co[2],
            cross_track_error: co[3],
            kp: co[4],
            ki: co[5],
            kd: co[6],
            progress: co[7],
            finished: out.finished[0],
        });
        let h = match s.clock.step(k, time, s.step, s.stop_time) {
            Some(h) if !out.finished[0] => h,
            _ => break,
        };
        fmus.write(&out)?;
        for inst in fmus.all() {
            inst.call("fmi2DoStep", |i| i.do_step(time, h))?;
        }
        time = s.clock.next(k, time, h, s.step);
    }
    for inst in fmus.all() {
        inst.call("fmi2Terminate", |i| i.terminate())?;
    }
    Ok(samples)
}

/// Peak steering-angle deviation after settling [rad]: the largest |e_θ| =
/// |wrap(θ_ref − θ)| (the steering loop's error, the `heading_error` output) over the
/// samples at `t ≥ settled_after` while the robot drives (`v > 0.2 m/s`, so the
/// turn-in-place before the start and the braking at the end are left out).
///
/// Why e_θ and not the heading against the route tangent: Fig. 6 compares the same loops
/// with and without the FNN's gain tuning, so the quantity is the error of the loop whose
/// gains change. The tangent deviation also contains the heading the guidance commands on
/// purpose, the crab angle against side slip and the look-ahead correction of the
/// cross-track error; that part is identical for both controllers and physically needed
/// (a robot held on the tangent drifts sideways under side slip).
///
/// `settled_after` must exclude the acquisition of the route from the start pose: that is
/// reference tracking, not disturbance rejection.
pub fn peak_deviation_after_settling(samples: &[Sample], settled_after: f64) -> f64 {
    samples
        .iter()
        .filter(|s| s.t >= settled_after && s.v > 0.2)
        .map(|s| s.heading_error.abs())
        .fold(0.0, f64::max)
}

const PLANT_OUT: [u32; 6] = [
    plant::X,
    plant::Y,
    plant::THETA,
    plant::V_LEFT,
    plant::V_RIGHT,
    plant::V,
];
const TERRAIN_OUT: [u32; 7] = [
    terr::SLIP_LEFT,
    terr::SLIP_RIGHT,
    terr::SIDE_SLIP,
    terr::ICR_EXPANSION,
    terr::LOAD_LEFT,
    terr::LOAD_RIGHT,
    terr::SLOPE,
];
const PLANT_TERRAIN_IN: [u32; 7] = [
    plant::SLIP_LEFT,
    plant::SLIP_RIGHT,
    plant::SIDE_SLIP,
    plant::ICR_EXPANSION,
    plant::LOAD_LEFT,
    plant::LOAD_RIGHT,
    plant::SLOPE,
];
const CONTROLLER_OUT: [u32; 8] = [
    ctrl::U_LEFT,
    ctrl::U_RIGHT,
    ctrl::HEADING_ERROR,
    ctrl::CROSS_TRACK_ERROR,
    ctrl::KP,
    ctrl::KI,
    ctrl::KD,
    ctrl::PROGRESS,
];
const SENSORS_OUT: [u32; 5] = [
    sens::X_MEASURED,
    sens::Y_MEASURED,
    sens::THETA_MEASURED,
    sens::V_LEFT_MEASURED,
    sens::V_RIGHT_MEASURED,
];

/// The four instances of the loop: controller, plant, sensors, terrain.
struct Loop {
    c: Instance,
    p: Instance,
    m: Instance,
    t: Instance,
}

/// The outputs the loop couples, as last read.
#[derive(Default)]
struct Outputs {
    plant: [f64; 6],
    terrain: [f64; 7],
    controller: [f64; 8],
    sensors: [f64; 5],
    finished: [bool; 1],
}

impl Loop {
    fn all(&mut self) -> [&mut Instance; 4] {
        [&mut self.c, &mut self.p, &mut self.m, &mut self.t]
    }

    fn read(&mut self, o: &mut Outputs) -> Result<(), Error> {
        self.p
            .call("fmi2GetReal", |i| i.get_real(&PLANT_OUT, &mut o.plant))?;
        self.t
            .call("fmi2GetReal", |i| i.get_real(&TERRAIN_OUT, &mut o.terrain))?;
        self.m
            .call("fmi2GetReal", |i| i.get_real(&SENSORS_OUT, &mut o.sensors))?;
        self.c.call("fmi2GetReal", |i| {
            i.get_real(&CONTROLLER_OUT, &mut o.controller)
        })?;
        self.c.call("fmi2GetBoolean", |i| {
            i.get_boolean(&[ctrl::FINISHED], &mut o.finished)
        })?;
        Ok(())
    }

    /// Every connection of the shipped systems: robot → sensors → controller → robot,
    /// the robot's truth → terrain → robot.
    fn write(&mut self, o: &Outputs) -> Result<(), Error> {
        let (po, to, co, mo) = (&o.plant, &o.terrain, &o.controller, &o.sensors);
        self.c.call("fmi2SetReal", |i| {
            i.set_real(
                &[ctrl::X, ctrl::Y, ctrl::THETA, ctrl::V_LEFT, ctrl::V_RIGHT],
                mo,
            )
        })?;
        self.m.call("fmi2SetReal", |i| {
            i.set_real(
                &[sens::X, sens::Y, sens::THETA, sens::V_LEFT, sens::V_RIGHT],
                &po[..5],
            )
        })?;
        self.t.call("fmi2SetReal", |i| {
            i.set_real(&[terr::X, terr::Y, terr::V], &[po[0], po[1], po[5]])
        })?;
        self.p.call("fmi2SetReal", |i| {
            i.set_real(&[plant::U_LEFT, plant::U_RIGHT], &co[..2])
        })?;
        self.p
            .call("fmi2SetReal", |i| i.set_real(&PLANT_TERRAIN_IN, to))?;
        Ok(())
    }
}
