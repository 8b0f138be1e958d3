//! The patched rapier (vendor/rapier3d/PATCHED.md) assembles the robot's mass matrix sparsely, on each link's
//! ancestor columns; the upstream dense assembly stays selectable. Both must give the same matrices in
//! every pose the simulator reaches, and so the same simulation. By default the sparse assembly is fused
//! and the matrices are factored by a tree-sparse factorisation instead of the LU: the same systems,
//! solved to rounding.

use std::time::Duration;

use control::walk::WalkEngine;
use protocol::Actuation;
use rapier3d::dynamics::Multibody;
use rapier3d::math::Real;
use rapier3d::na::{DMatrix, DVector};
use sim::{ArmModel, DisturbanceConfig, SimConfig, Simulation, StartPose};

/// Relative tolerance of the matrix comparison; both paths do the same floating-point operations on the
/// non-zero terms, so any real difference is far above it.
const RELATIVE_TOLERANCE: f64 = 1e-5;

/// The poses of the comparisons: walking with swinging arms and pushes (actuated and rigid arms) and a fall
/// from lying on the front.
fn varied_configs() -> [(&'static str, SimConfig); 3] {
    let pushes = DisturbanceConfig {
        push_rate: 2.0,
        ..DisturbanceConfig::default()
    };
    [
        (
            "actuated arms, walking, pushed",
            SimConfig {
                arms: ArmModel::Actuated,
                disturbances: pushes,
                ..SimConfig::default()
            },
        ),
        (
            "rigid arms, walking, pushed",
            SimConfig {
                arms: ArmModel::Rigid,
                disturbances: pushes,
                ..SimConfig::default()
            },
        ),
        (
            "actuated arms, falling from lying on the front",
            SimConfig {
                arms: ArmModel::Actuated,
                start: StartPose::LyingFront,
                ..SimConfig::default()
            },
        ),
    ]
}

/// A flat open-loop walk with the arms swinging, so that legs and arms pass through varied poses.
struct Walker {
    simulation: Simulation,
    engine: WalkEngine,
    command: Actuation,
    cycles: u32,
}

impl Walker {
    /// `dense`: upstream's dense assembly and LU; else the sparse assembly, factored by the tree
    /// factorisation if `tree` (the default) or by the LU.
    /// The velocity terms are semi-implicit on every path, as upstream, so that the paths compare the
    /// same model ([`explicit_velocity_terms_walk_the_same_half_second`] tests the explicit ones).
    fn new(config: SimConfig, dense: bool, tree: bool) -> Walker {
        let mut simulation = Simulation::new(config).expect("the simulator builds");
        simulation.set_explicit_velocity_rate(0.0);
        simulation.set_dense_mass_matrix(dense);
        simulation.set_tree_factorisation(tree);
        assert_eq!(
            simulation.dense_mass_matrix(),
            dense,
            "the assembly switch reaches the multibody"
        );
        assert_eq!(
            simulation.tree_factorisation(),
            tree,
            "the factorisation switch reaches the multibody"
        );
        let mut engine = WalkEngine::new();
        engine
            .set_program(control::gait::default_flat_program())
            .expect("the default gait is accepted");
        Walker {
            simulation,
            engine,
            command: sim::stand_actuation(),
            cycles: 0,
        }
    }

    fn step(&mut self) {
        let output = self.engine.step(Duration::from_millis(12));
        self.command.position.legs = output.legs.map(|v| v as f32);
        self.command.position.hip_yaw_pitch = output.hip_yaw_pitch as f32;
        // Arms through a wide range (about ±0.8 rad), the two sides out of phase.
        let phase = f64::from(self.cycles) * 0.012 * 3.0;
        for (arm, offset) in [
            (&mut self.command.position.left_arm, 0.0),
            (&mut self.command.position.right_arm, 1.3),
        ] {
            arm.shoulder_pitch = (1.4 + 0.8 * (phase + offset).sin()) as f32;
            arm.shoulder_roll = (0.3 * (1.7 * phase + offset).cos()).abs() as f32;
            arm.elbow_yaw = (0.8 * (0.9 * phase + offset).sin()) as f32;
            arm.elbow_roll = (-0.2 - 0.6 * (1.3 * phase + offset).sin().abs()) as f32;
        }
        self.simulation.step(&self.command);
        self.cycles += 1;
    }
}

/// Largest `|a − b|` over `|b|`, with entries below 1e-9 of the matrix's largest counted against that.
fn relative_difference(a: &DMatrix<Real>, b: &DMatrix<Real>) -> f64 {
    assert_eq!(a.shape(), b.shape(), "mass matrices of different shapes");
    let scale = f64::from(b.amax()).max(f64::MIN_POSITIVE);
    a.iter()
        .zip(b.iter())
        .map(|(&x, &y)| {
            let (x, y) = (f64::from(x), f64::from(y));
            (x - y).abs() / y.abs().max(1e-9 * scale)
        })
        .fold(0.0, f64::max)
}

/// A clone of the walker's multibody with its mass matrices re-assembled and factored by the given path
/// (the run itself is untouched).
fn reassembled(walker: &Walker, dense: bool, tree: bool) -> Multibody {
    let config = walker.simulation.config();
    let dt = config.timestep.as_secs_f32() / config.solver_iterations as f32;
    let (multibody, bodies) = walker.simulation.multibody().expect("the robot has a multibody");
    let mut clone = multibody.clone();
    clone.set_dense_mass_matrix(dense);
    clone.set_tree_factorisation(tree);
    clone.update_mass_matrix(dt, bodies);
    clone
}

/// Largest `|a − b|` at `(i, j)` over `√(|b_ii|·|b_jj|)`, the natural scale of a mass matrix's entry (the
/// coupling of two DoFs against their own inertias): for the fused assembly, whose sums are computed in
/// another order, where [`relative_difference`] would count the rounding of a small off-diagonal entry
/// left by cancellation against the entry itself.
fn scaled_difference(a: &DMatrix<Real>, b: &DMatrix<Real>) -> f64 {
    assert_eq!(a.shape(), b.shape(), "mass matrices of different shapes");
    let mut largest = 0.0f64;
    for j in 0..b.ncols() {
        for i in 0..b.nrows() {
            let scale = (f64::from(b[(i, i)]).abs() * f64::from(b[(j, j)]).abs())
                .sqrt()
                .max(f64::MIN_POSITIVE);
            largest = largest.max(f64::from((a[(i, j)] - b[(i, j)]).abs()) / scale);
        }
    }
    largest
}

/// Re-assembles the mass matrices of the walker's current state with both assemblies (the sparse one
/// plain if not `fused`, else fused as on the tree path) and returns the largest relative differences of
/// `augmented_mass` and `acc_augmented_mass`.
fn compare_paths(walker: &Walker, fused: bool) -> (f64, f64) {
    let sparse = reassembled(walker, false, fused);
    let dense = reassembled(walker, true, false);
    assert!(
        dense.augmented_mass().amax() > 0.0,
        "the dense path assembled a matrix"
    );
    if fused {
        // The fused assembly sums the upper triangle and mirrors it: exactly symmetric.
        let mass = sparse.augmented_mass();
        assert_eq!(
            mass,
            &mass.transpose(),
            "the fused augmented_mass is exactly symmetric"
        );
    }
    let difference = if fused {
        scaled_difference
    } else {
        relative_difference
    };
    (
        difference(sparse.augmented_mass(), dense.augmented_mass()),
        difference(sparse.acc_augmented_mass(), dense.acc_augmented_mass()),
    )
}

#[test]
fn sparse_and_dense_assembly_give_the_same_mass_matrices_in_varied_poses() {
    for (name, config) in varied_configs() {
        let mut walker = Walker::new(config, false, true);
        let mut compared = 0;
        for cycle in 0..250 {
            walker.step();
            if cycle % 10 == 0 {
                for (assembly, fused) in [("sparse", false), ("fused sparse", true)] {
                    let (mass, acc_mass) = compare_paths(&walker, fused);
                    assert!(
                        mass <= RELATIVE_TOLERANCE && acc_mass <= RELATIVE_TOLERANCE,
                        "{name}, cycle {cycle}: {assembly} and dense mass matrices differ by {mass:.3e} \
                         (augmented_mass) and {acc_mass:.3e} (acc_augmented_mass), more than \
                         {RELATIVE_TOLERANCE:e}"
                    );
                }
                compared += 1;
            }
        }
        assert_eq!(compared, 25, "{name}: every pose was compared");
    }
}

/// Largest `|a − b|` over the largest `|b|` (the solutions' scale).
fn solution_difference(a: &DMatrix<Real>, b: &DMatrix<Real>) -> f64 {
    let scale = f64::from(b.amax()).max(f64::MIN_POSITIVE);
    f64::from((a - b).amax()) / scale
}

/// Relative tolerance of the tree factorisation's solves against the dense LU's, both in `f32` (the tree
/// path's matrices also differ from the dense ones by rounding). Measured: at most 3.9e-6 (see
/// `docs/sim.md`); a wrong parent index gives differences of order 1.
const SOLVE_TOLERANCE: f64 = 2e-4;

#[test]
fn tree_factorisation_solves_like_the_dense_lu_in_varied_poses() {
    let mut largest = 0.0f64;
    for (name, config) in varied_configs() {
        let mut walker = Walker::new(config, false, true);
        for cycle in 0..250 {
            walker.step();
            if cycle % 10 != 0 {
                continue;
            }
            let dense = reassembled(&walker, true, false);
            let tree = reassembled(&walker, false, true);
            assert!(
                tree.tree_factored(),
                "{name}, cycle {cycle}: the tree factorisation applies"
            );
            assert!(
                !dense.tree_factored(),
                "{name}, cycle {cycle}: the dense path factors with the LU"
            );
            let n = dense.ndofs();
            // Every unit vector (the joint motors' and limits' solves) and a full vector (a contact's).
            let rhs = DMatrix::from_fn(n, n + 1, |r, c| {
                if c < n {
                    Real::from(u8::from(r == c))
                } else {
                    (r as Real * 0.37 + 0.2).sin()
                }
            });
            for (matrix, acc) in [("augmented_mass", false), ("acc_augmented_mass", true)] {
                let (mut by_lu, mut by_tree) = (rhs.clone(), rhs.clone());
                if acc {
                    dense.solve_acc_augmented_mass_mut(&mut by_lu);
                    tree.solve_acc_augmented_mass_mut(&mut by_tree);
                } else {
                    dense.solve_augmented_mass_mut(&mut by_lu);
                    tree.solve_augmented_mass_mut(&mut by_tree);
                }
                let difference = solution_difference(&by_tree, &by_lu);
                largest = largest.max(difference);
                assert!(
                    difference <= SOLVE_TOLERANCE,
                    "{name}, cycle {cycle}: {matrix} solved by the tree factorisation differs from the \
                     dense LU by {difference:.3e} (relative), more than {SOLVE_TOLERANCE:e}"
                );
            }
            // The cached unit solves of the constraint builders are the tree's solves.
            for dof in 0..n {
                let mut cached = DVector::zeros(n);
                cached[dof] = 1.0;
                let mut solved = cached.clone();
                tree.solve_unit_inv_augmented_mass(dof, &mut cached.rows_mut(0, n));
                tree.solve_augmented_mass_mut(&mut solved);
                assert_eq!(cached, solved, "{name}, cycle {cycle}: cached M⁻¹·e_{dof}");
            }
        }
    }
    println!("largest relative difference of the tree and LU solves: {largest:.3e}");
}

/// Walks the given path (`tree`: the fused sparse assembly and the tree factorisation; else the sparse
/// assembly and the LU) beside upstream's dense one for half a second, with actuated arms, and returns
/// the largest difference of the torso's position (m) or attitude (rad). Both rebuild the mass matrices
/// every substep, as upstream (the conditions the tolerances were measured in): how much a walk amplifies
/// rounding depends on the run: with a rebuild every second substep this comparison drifted 2.6e-4,
/// once per step 1.1e-5 (docs/sim.md, "Speed").
fn half_second_drift_from_dense(tree: bool) -> f64 {
    let config = SimConfig {
        arms: ArmModel::Actuated,
        mass_matrix_interval: 1,
        ..SimConfig::default()
    };
    let sparse = Walker::new(config.clone(), false, tree);
    let dense = Walker::new(config, true, false);
    half_second_drift(sparse, dense)
}

/// Prints the largest drift of two half-second walks (`half_second_drift`) and asserts that it is within
/// `PER_STEP_DRIFT_TOLERANCE`, naming the pair (`what`) in both.
fn assert_within_per_step_drift(largest: f64, what: &str) {
    println!("{what}, 0.5 s of walking: {largest:.3e} (m or rad)");
    assert!(
        largest <= PER_STEP_DRIFT_TOLERANCE,
        "{what}: the runs drift apart by {largest:.3e} (m or rad) within 0.5 s of walking, more than \
         {PER_STEP_DRIFT_TOLERANCE:e}"
    );
}

/// Walks both for half a second and returns the largest difference of the torso's position (m) or
/// attitude (rad).
fn half_second_drift(mut sparse: Walker, mut dense: Walker) -> f64 {
    let mut largest = 0.0f64;
    while sparse.simulation.time() < Duration::from_millis(500) {
        sparse.step();
        dense.step();
        let (a, b) = (sparse.simulation.ground_truth(), dense.simulation.ground_truth());
        let torso = (0..3)
            .map(|k| (a.torso.position[k] - b.torso.position[k]).abs())
            .fold(0.0, f64::max);
        let attitude = [
            a.torso.roll - b.torso.roll,
            a.torso.pitch - b.torso.pitch,
            a.torso.yaw - b.torso.yaw,
        ]
        .iter()
        .map(|d| d.abs())
        .fold(0.0, f64::max);
        largest = largest.max(torso).max(attitude);
    }
    assert!(
        sparse.simulation.ground_truth().distance > 0.0,
        "the robot walked"
    );
    largest
}

#[test]
fn sparse_and_dense_assembly_walk_the_same_half_second() {
    let largest = half_second_drift_from_dense(false);
    assert!(
        largest <= 1e-6,
        "the sparse and dense runs drift apart by {largest:.3e} (m or rad) within 0.5 s of walking"
    );
}

/// The tree path's matrices and solves differ from the dense path's by rounding only (the tests above),
/// but the walk amplifies rounding: with the tree factorisation alone, on matrices equal bit for bit to
/// the dense ones, the runs drifted 2.8e-5 apart within 0.5 s; with the fused assembly too, 5.5e-5
/// (docs/sim.md). A real difference (a dropped Coriolis term) drifted 4.8e-4.
const TREE_DRIFT_TOLERANCE: f64 = 1.5e-4;

#[test]
fn tree_factorisation_walks_the_same_half_second_as_the_dense_lu() {
    let largest = half_second_drift_from_dense(true);
    println!("tree path against dense, 0.5 s of walking: {largest:.3e} (m or rad)");
    assert!(
        largest <= TREE_DRIFT_TOLERANCE,
        "the tree and dense runs drift apart by {largest:.3e} (m or rad) within 0.5 s of walking, more \
         than {TREE_DRIFT_TOLERANCE:e}"
    );
}

/// The mass matrices rebuilt once per physics step (`Simulation::set_mass_matrix_interval(4)`,
/// no motion limit, vendor/rapier3d/PATCHED.md item 13; the default adds a motion limit) against every
/// substep (upstream), both on the tree path: a modelling change, not rounding (the later substeps solve with the step's first matrices), so
/// it drifts more than the tree path's rounding: measured 3.9e-3 (the torso's attitude, rad; its position
/// 0.35 mm) within 0.5 s of this walk with swinging arms, where a fifth substep per step (every
/// substep) moves it by 1.3e-2 and the tree path's rounding by 1.1e-5 (docs/sim.md, "Speed").
const PER_STEP_DRIFT_TOLERANCE: f64 = 1e-2;

#[test]
fn mass_matrix_once_per_step_walks_the_same_half_second() {
    let config = SimConfig {
        arms: ArmModel::Actuated,
        ..SimConfig::default()
    };
    assert_eq!(
        config.mass_matrix_interval, 4,
        "once per step is the default interval"
    );
    assert_eq!(config.mass_matrix_motion_limit, 0.003, "with a motion limit");
    assert!(config.mass_matrix_motion_weighted, "weighted by the mass moved");
    let mut per_step = Walker::new(config.clone(), false, true);
    let mut per_substep = Walker::new(config, false, true);
    assert_eq!(
        per_substep.simulation.mass_matrix_interval(),
        4,
        "the config reaches the multibody"
    );
    assert!(
        (per_substep.simulation.mass_matrix_motion_limit() - 0.003).abs() < 1e-9,
        "the config reaches the multibody"
    );
    per_step.simulation.set_mass_matrix_motion_limit(0.0);
    per_substep.simulation.set_mass_matrix_interval(1);
    assert_eq!(
        per_step.simulation.mass_matrix_interval(),
        4,
        "the switch reaches the multibody"
    );
    assert_eq!(
        per_substep.simulation.mass_matrix_interval(),
        1,
        "the switch reaches the multibody"
    );
    let largest = half_second_drift(per_step, per_substep);
    assert_within_per_step_drift(largest, "mass matrix once per step against every substep");
}

/// Skipping the physics step's first forward kinematics when nothing it reads changed
/// (`Simulation::set_skip_unchanged_forward_kinematics`, vendor/rapier3d/PATCHED.md item 14) must leave
/// the simulation exactly as it was: the same torso, bit for bit, over half a second of walking with
/// swinging arms (default configuration otherwise), also after 20 cycles and a `Simulation::reset`.
#[test]
fn skipping_unchanged_forward_kinematics_changes_nothing() {
    let config = SimConfig {
        arms: ArmModel::Actuated,
        ..SimConfig::default()
    };
    for reset in [false, true] {
        let mut skipping = Walker::new(config.clone(), false, true);
        let mut every_step = Walker::new(config.clone(), false, true);
        assert!(
            skipping.simulation.skip_unchanged_forward_kinematics(),
            "skipping is the default"
        );
        every_step.simulation.set_skip_unchanged_forward_kinematics(false);
        assert!(
            !every_step.simulation.skip_unchanged_forward_kinematics(),
            "the switch reaches the multibody"
        );
        if reset {
            for walker in [&mut skipping, &mut every_step] {
                for _ in 0..20 {
                    walker.step();
                }
                walker.simulation.reset();
                walker.cycles = 0;
            }
            assert!(
                skipping.simulation.skip_unchanged_forward_kinematics(),
                "kept across reset"
            );
            assert!(
                !every_step.simulation.skip_unchanged_forward_kinematics(),
                "kept across reset"
            );
        }
        let largest = half_second_drift(skipping, every_step);
        assert_eq!(
            largest, 0.0,
            "after a reset: {reset}; the runs drift apart by {largest:.3e}"
        );
    }
}

/// The default's explicit velocity terms below `SimConfig::explicit_velocity_rate` (3 rad/s,
/// vendor/rapier3d/PATCHED.md item 15) against semi-implicit ones, everything else the default (once
/// per step or when moved, actuated arms): a modelling change, so the runs part (the test fails if they
/// do not, which would mean the explicit terms never engaged), but within 0.5 s of walking by no more
/// than once per step may part from every substep (`PER_STEP_DRIFT_TOLERANCE`).
#[test]
fn explicit_velocity_terms_walk_the_same_half_second() {
    let config = SimConfig {
        arms: ArmModel::Actuated,
        ..SimConfig::default()
    };
    assert_eq!(config.explicit_velocity_rate, 3.0, "the default rate");
    let mut explicit = Walker::new(config.clone(), false, true);
    explicit.simulation.set_explicit_velocity_rate(3.0);
    let implicit = Walker::new(config, false, true);
    assert!(
        (explicit.simulation.explicit_velocity_rate() - 3.0).abs() < 1e-6,
        "the switch reaches the multibody"
    );
    assert_eq!(implicit.simulation.explicit_velocity_rate(), 0.0);
    let largest = half_second_drift(explicit, implicit);
    assert!(largest > 0.0, "the explicit terms never engaged");
    assert_within_per_step_drift(largest, "explicit against semi-implicit velocity terms");
}

/// The motion measure weighted by the mass each DoF moves (vendor/rapier3d/PATCHED.md item 17, the
/// default) rebuilds the matrices less often in the walk than item 13's largest unweighted velocity at the
/// same limit, and stays close to rebuilding every substep: within 0.5 s of this walk with swinging arms
/// it must drift no more than once per step without a limit may (`PER_STEP_DRIFT_TOLERANCE`).
#[test]
fn weighted_motion_measure_walks_the_same_half_second() {
    let config = SimConfig {
        arms: ArmModel::Actuated,
        ..SimConfig::default()
    };
    let weighted = Walker::new(config.clone(), false, true);
    let mut per_substep = Walker::new(config, false, true);
    assert!(
        weighted.simulation.mass_matrix_motion_weighted(),
        "the config reaches the multibody"
    );
    per_substep.simulation.set_mass_matrix_interval(1);
    per_substep.simulation.set_mass_matrix_motion_weighted(false);
    assert!(
        !per_substep.simulation.mass_matrix_motion_weighted(),
        "the switch reaches the multibody"
    );
    let largest = half_second_drift(weighted, per_substep);
    assert_within_per_step_drift(largest, "weighted motion limit against every substep");
}
