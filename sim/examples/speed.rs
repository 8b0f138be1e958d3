//! What the simulator's speed knobs cost in fidelity: for each arm model, physics timestep and solver
//! substep count (and with the soles' grip, `SimConfig::stiction`, on and off), an open-loop flat walk (default noise, no pushes) for a fixed time, printing the time per
//! 12 ms cycle, the real-time factor, the distance walked and the largest torso tilt, side by side with
//! the default configuration in the same run (configurations alternate in slices, so a busy machine slows
//! them alike). The default configurations also run with three mass-matrix paths of the patched rapier
//! (vendor/rapier3d/PATCHED.md): `dense`, upstream's dense assembly and LU
//! (`Simulation::set_dense_mass_matrix(true)`); `sparse`, the sparse assembly with upstream's LU
//! (`Simulation::set_tree_factorisation(false)`, bit for bit the dense simulation); `tree`, the sparse
//! assembly with the tree-sparse factorisation (the default). The ratios of their times are printed with
//! the largest difference of the torso's track from the dense run's.
//! Run: `cargo run --release -p sim --example speed -- [SECONDS]`. For a profile of one path,
//! `-- SECONDS dense`, `-- SECONDS sparse`, `-- SECONDS tree`, `-- SECONDS half`, `-- SECONDS step` or
//! `-- SECONDS auto` (tree with the mass matrix rebuilt every second substep, once per physics step, or as
//! the default configuration says: once per step or earlier when the robot moves fast;
//! `Simulation::set_mass_matrix_interval`, `set_mass_matrix_motion_limit`; `tree` and the others every
//! substep, as upstream), or `-- SECONDS implicit` (the default's rebuilds with the velocity terms always
//! semi-implicit, `Simulation::set_explicit_velocity_rate(0.0)`; every path but `auto` keeps them so)
//! runs the default configuration (actuated arms; `-- SECONDS PATH rigid` the rigid ones) with it only;
//! several paths separated by commas run side by side (`-- 20 implicit,auto`).

use std::time::{Duration, Instant};

use control::walk::WalkEngine;
use protocol::Actuation;
use sim::{ArmModel, DisturbanceConfig, SimConfig, Simulation};

/// How the robot's mass matrix is assembled and factored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Path {
    /// Upstream: dense assembly, LU.
    Dense,
    /// Sparse assembly, LU (bit for bit `Dense`).
    Sparse,
    /// Sparse assembly, tree-sparse factorisation (the default).
    Tree,
    /// `Tree` with the mass matrices rebuilt every second substep (`Simulation::set_mass_matrix_interval`).
    Half,
    /// `Tree` with the mass matrices rebuilt once per physics step, not every substep.
    Step,
    /// `Tree` with the default configuration's rebuilds: once per physics step, or earlier when the robot
    /// moves fast (`SimConfig::mass_matrix_motion_limit`); and its explicit velocity terms below
    /// `SimConfig::explicit_velocity_rate`.
    Auto,
    /// `Auto` with the velocity terms always semi-implicit (`Simulation::set_explicit_velocity_rate(0.0)`,
    /// the default before PATCHED.md item 15).
    Implicit,
}

impl Path {
    fn parse(text: &str) -> Option<Path> {
        match text {
            "dense" => Some(Path::Dense),
            "sparse" => Some(Path::Sparse),
            "tree" => Some(Path::Tree),
            "half" => Some(Path::Half),
            "step" => Some(Path::Step),
            "auto" => Some(Path::Auto),
            "implicit" => Some(Path::Implicit),
            _ => None,
        }
    }

    fn label(self) -> &'static str {
        match self {
            Path::Dense => "  DENSE assembly + LU",
            Path::Sparse => "  sparse assembly + LU",
            Path::Tree => "",
            Path::Half => "  tree, mass matrix every 2nd substep",
            Path::Step => "  tree, mass matrix once per STEP",
            Path::Auto => "  tree, mass matrix once per step or when MOVED (the default)",
            Path::Implicit => "  tree, once per step or when moved, velocity terms always IMPLICIT",
        }
    }
}

struct Variant {
    name: String,
    arms: ArmModel,
    timestep_ms: u64,
    solver_iterations: u32,
    stiction: bool,
    path: Path,
    /// Torso position after each cycle, to compare the paths' runs of one configuration.
    track: Vec<[f64; 3]>,
    simulation: Simulation,
    engine: WalkEngine,
    command: Actuation,
    elapsed: f64,
    max_tilt: f64,
    fell: bool,
}

fn variant(
    arms: ArmModel,
    timestep_ms: u64,
    solver_iterations: u32,
    stiction: bool,
    path: Path,
) -> Option<Variant> {
    let config = SimConfig {
        stiction,
        arms,
        timestep: Duration::from_millis(timestep_ms),
        solver_iterations,
        disturbances: DisturbanceConfig {
            push_rate: 0.0,
            ..DisturbanceConfig::default()
        },
        ..SimConfig::default()
    };
    let mut simulation = Simulation::new(config).ok()?;
    simulation.set_dense_mass_matrix(path == Path::Dense);
    simulation.set_tree_factorisation(!matches!(path, Path::Dense | Path::Sparse));
    // Every path but `Auto` and `Implicit` sets its rebuilds explicitly, without the motion limit; every
    // path but `Auto` keeps the velocity terms semi-implicit, as upstream.
    if !matches!(path, Path::Auto | Path::Implicit) {
        simulation.set_mass_matrix_motion_limit(0.0);
        simulation.set_mass_matrix_interval(match path {
            Path::Half => 2,
            Path::Step => solver_iterations,
            Path::Dense | Path::Sparse | Path::Tree | Path::Auto | Path::Implicit => 1,
        });
    }
    if path != Path::Auto {
        simulation.set_explicit_velocity_rate(0.0);
    }
    let mut engine = WalkEngine::new();
    engine.set_program(control::gait::default_flat_program()).ok()?;
    let arm_name = match arms {
        ArmModel::Actuated => "actuated",
        ArmModel::Rigid => "rigid",
    };
    Some(Variant {
        name: format!(
            "arms {arm_name:8} step {timestep_ms:2} ms  substeps {solver_iterations}{}{}",
            if stiction { "" } else { "  soles' grip off" },
            path.label()
        ),
        arms,
        timestep_ms,
        solver_iterations,
        stiction,
        path,
        track: Vec::new(),
        simulation,
        engine,
        command: sim::stand_actuation(),
        elapsed: 0.0,
        max_tilt: 0.0,
        fell: false,
    })
}

impl Variant {
    /// Whether `other` walked the same configuration (arms, step, substeps, soles' grip), whatever its
    /// mass-matrix path: the rows compared side by side.
    fn same_configuration(&self, other: &Variant) -> bool {
        self.arms == other.arms
            && self.timestep_ms == other.timestep_ms
            && self.solver_iterations == other.solver_iterations
            && self.stiction == other.stiction
    }

    fn run(&mut self, cycles: u32) {
        let start = Instant::now();
        for _ in 0..cycles {
            if self.fell {
                break;
            }
            let output = self.engine.step(Duration::from_millis(12));
            self.command.position.legs = output.legs.map(|v| v as f32);
            std::hint::black_box(self.simulation.step(&self.command));
            let truth = self.simulation.ground_truth();
            self.max_tilt = self.max_tilt.max(truth.torso.tilt());
            self.track.push(truth.torso.position);
            self.fell = truth.fallen;
        }
        self.elapsed += start.elapsed().as_secs_f64();
    }

    /// Wall time per simulated 12 ms cycle, s.
    fn per_cycle(&self) -> f64 {
        self.elapsed / (self.simulation.time().as_secs_f64() / 0.012)
    }
}

fn main() {
    let seconds: f64 = std::env::args()
        .nth(1)
        .and_then(|text| text.parse().ok())
        .unwrap_or(20.0);
    // One path, or several separated by commas (`implicit,auto`: the two side by side).
    let only = match std::env::args().nth(2) {
        None => None,
        Some(text) => match text.split(',').map(Path::parse).collect::<Option<Vec<Path>>>() {
            Some(paths) => Some(paths),
            None => {
                eprintln!(
                    "speed: the second argument is 'dense', 'sparse', 'tree', 'half', 'step', 'auto' or 'implicit' (one path only), or several separated by commas, not {text:?}"
                );
                std::process::exit(2);
            }
        },
    };
    // `-- SECONDS PATH rigid` profiles the rigid arms instead of the actuated ones.
    let only_arms = match std::env::args().nth(3).as_deref() {
        Some("rigid") => ArmModel::Rigid,
        _ => ArmModel::Actuated,
    };
    // The last field selects the mass-matrix path: the two default configurations run with all three, the
    // others with the default (tree) one only.
    let mut variants: Vec<Variant> = [
        (ArmModel::Actuated, 4, 4, true, Path::Tree),
        (ArmModel::Actuated, 4, 4, true, Path::Half),
        (ArmModel::Actuated, 4, 4, true, Path::Step),
        (ArmModel::Actuated, 4, 4, true, Path::Auto),
        (ArmModel::Actuated, 4, 4, true, Path::Implicit),
        (ArmModel::Actuated, 4, 4, true, Path::Sparse),
        (ArmModel::Actuated, 4, 4, true, Path::Dense),
        (ArmModel::Rigid, 4, 4, true, Path::Tree),
        (ArmModel::Rigid, 4, 4, true, Path::Half),
        (ArmModel::Rigid, 4, 4, true, Path::Step),
        (ArmModel::Rigid, 4, 4, true, Path::Auto),
        (ArmModel::Rigid, 4, 4, true, Path::Implicit),
        (ArmModel::Rigid, 4, 4, true, Path::Sparse),
        (ArmModel::Rigid, 4, 4, true, Path::Dense),
        (ArmModel::Actuated, 4, 4, false, Path::Tree),
        (ArmModel::Rigid, 4, 4, false, Path::Tree),
        (ArmModel::Actuated, 4, 2, true, Path::Tree),
        (ArmModel::Actuated, 4, 1, true, Path::Tree),
        (ArmModel::Actuated, 6, 2, true, Path::Tree),
        (ArmModel::Actuated, 6, 3, true, Path::Tree),
        (ArmModel::Actuated, 12, 4, true, Path::Tree),
        (ArmModel::Actuated, 12, 6, true, Path::Tree),
        (ArmModel::Rigid, 6, 2, true, Path::Tree),
    ]
    .into_iter()
    .filter(|&(arms, step, iterations, stiction, path)| match only {
        Some(ref only) => {
            arms == only_arms && step == 4 && iterations == 4 && stiction && only.contains(&path)
        }
        None => true,
    })
    .filter_map(|(arms, step, iterations, stiction, path)| variant(arms, step, iterations, stiction, path))
    .collect();
    let slices = 10u32;
    let cycles = (seconds / 0.012 / f64::from(slices)).round() as u32;
    for _ in 0..slices {
        for variant in &mut variants {
            variant.run(cycles);
        }
    }
    println!("{seconds} s open-loop flat walk, no pushes, seed 0");
    for variant in &variants {
        let truth = variant.simulation.ground_truth();
        let done = variant.simulation.time().as_secs_f64();
        println!(
            "{}: {:.3} ms/cycle = {:5.1}x real time; walked {:.3} m in {:.1} s, max tilt {:.3} rad{}",
            variant.name,
            variant.per_cycle() * 1e3,
            0.012 / variant.per_cycle(),
            truth.distance,
            done,
            variant.max_tilt,
            if variant.fell { ", FELL" } else { "" }
        );
    }
    println!("mass-matrix paths against upstream's dense one, same configuration, same run:");
    for dense in variants.iter().filter(|v| v.path == Path::Dense) {
        for path in [Path::Sparse, Path::Tree, Path::Half, Path::Step, Path::Auto] {
            let Some(other) = variants
                .iter()
                .find(|v| v.path == path && v.same_configuration(dense))
            else {
                continue;
            };
            let divergence = divergence(&other.track, &dense.track);
            println!(
                "arms {:8} {:6}: dense {:.3} ms/cycle, {path:?} {:.3} ms/cycle: {:.2}x as fast; torso \
                 tracks differ by at most {divergence:.3e} m over {} cycles",
                format!("{:?}", dense.arms).to_lowercase(),
                format!("{path:?}").to_lowercase(),
                dense.per_cycle() * 1e3,
                other.per_cycle() * 1e3,
                dense.per_cycle() / other.per_cycle(),
                other.track.len().min(dense.track.len()),
            );
        }
    }
    // The mass matrix rebuilt less often against every substep (upstream), which they would replace.
    println!(
        "mass matrix every 2nd substep / once per step / the default against every substep (all tree), same run:"
    );
    for tree in variants.iter().filter(|v| v.path == Path::Tree) {
        for path in [Path::Half, Path::Step, Path::Implicit, Path::Auto] {
            let Some(other) = variants
                .iter()
                .find(|v| v.path == path && v.same_configuration(tree))
            else {
                continue;
            };
            println!(
                "arms {:8} {:4}: every substep {:.3} ms/cycle, {path:?} {:.3} ms/cycle: {:.2}x as fast; \
                 torso tracks differ by at most {:.3e} m over {} cycles",
                format!("{:?}", tree.arms).to_lowercase(),
                format!("{path:?}").to_lowercase(),
                tree.per_cycle() * 1e3,
                other.per_cycle() * 1e3,
                tree.per_cycle() / other.per_cycle(),
                divergence(&other.track, &tree.track),
                other.track.len().min(tree.track.len()),
            );
        }
    }
    // The default's explicit velocity terms against the same rebuilds with semi-implicit ones.
    println!("the default against its velocity terms always semi-implicit (PATCHED.md item 15), same run:");
    for implicit in variants.iter().filter(|v| v.path == Path::Implicit) {
        let Some(auto) = variants
            .iter()
            .find(|v| v.path == Path::Auto && v.same_configuration(implicit))
        else {
            continue;
        };
        println!(
            "arms {:8}: implicit {:.3} ms/cycle ({:.1}x), default {:.3} ms/cycle ({:.1}x): {:.2}x as fast; \
             torso tracks differ by at most {:.3e} m over {} cycles",
            format!("{:?}", implicit.arms).to_lowercase(),
            implicit.per_cycle() * 1e3,
            0.012 / implicit.per_cycle(),
            auto.per_cycle() * 1e3,
            0.012 / auto.per_cycle(),
            implicit.per_cycle() / auto.per_cycle(),
            divergence(&auto.track, &implicit.track),
            auto.track.len().min(implicit.track.len()),
        );
    }
}

/// Largest distance between two torso tracks, cycle by cycle: 0 when the runs agree exactly.
fn divergence(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(a, b)| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt())
        .fold(0.0, f64::max)
}
