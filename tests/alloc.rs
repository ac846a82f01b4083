//! The simulator's derivative allocates nothing: a counting global allocator (its own test
//! binary, so that it counts only this test's heap traffic) sees zero allocations across many
//! `rhs` calls after a warm-up, for every coordinate locked (the isometric protocols), for a
//! prescribed ramp, and for a free coordinate (hybrid dynamics).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use musclesim::compile::{compile, LoadOptions};
use musclesim::integrate::{FiniteDifferenceScratch, OdeSystem};
use musclesim::model::Model;
use musclesim::reproduce::ModelFiles;
use musclesim::simulate::{ExcitationFn, Motion, RunConfig, Simulator};

struct Counting;

thread_local! {
    /// Allocations (alloc, alloc_zeroed, realloc) made by this thread.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    // `try_with`: the thread-local may be gone while a thread shuts down.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

fn ankle() -> Model {
    let f = ModelFiles::embedded();
    compile(&f.urdf, &f.muscles, &LoadOptions::default())
        .expect("the shipped model compiles")
        .0
}

/// Allocations made by `n` derivative calls at distinct times and states (so that the
/// kinematics are recomputed whenever a coordinate moves), after one warm-up call.
fn derivative_allocations(model: &Model, motions: Vec<Motion>, n: usize) -> usize {
    let mut cfg = RunConfig::new(model, 1.0);
    cfg.motions = motions;
    cfg.excitations = vec![ExcitationFn::constant(0.7); model.muscles.len()];
    let mut sim = Simulator::new(model, cfg).expect("simulator");
    let y0 = sim.initial_state().expect("initial state");
    let mut y = y0.clone();
    let mut dydt = vec![0.0; y.len()];
    sim.rhs(0.0, &y, &mut dydt).expect("warm-up derivative");
    let before = allocations();
    for i in 0..n {
        let t = 1e-3 * i as f64;
        for (k, x) in y.iter_mut().enumerate() {
            *x = y0[k] * (1.0 + 1e-4 * ((i + k) % 7) as f64);
        }
        sim.rhs(t, &y, &mut dydt).expect("derivative");
        assert!(dydt.iter().all(|d| d.is_finite()), "{dydt:?}");
    }
    allocations() - before
}

/// The counter sees an allocation (else every test below would pass vacuously).
#[test]
fn the_counter_counts() {
    let before = allocations();
    let v = std::hint::black_box(vec![1u8; 16]);
    assert_eq!(allocations() - before, 1);
    drop(v);
}

#[test]
fn derivative_allocates_nothing_with_every_coordinate_locked() {
    let model = ankle();
    let motions = vec![Motion::Locked(0.1); model.nq()];
    assert_eq!(derivative_allocations(&model, motions, 1000), 0);
}

#[test]
fn derivative_allocates_nothing_with_a_prescribed_ramp() {
    let model = ankle();
    let mut motions = vec![Motion::Locked(-0.3); model.nq()];
    let ankle = model.coordinate("ankle_r").expect("ankle_r").0;
    motions[ankle] = Motion::Ramp {
        from: -0.2,
        to: 0.3,
        speed: 1.0,
    };
    assert_eq!(derivative_allocations(&model, motions, 1000), 0);
}

#[test]
fn derivative_allocates_nothing_with_a_free_coordinate() {
    let model = ankle();
    let mut motions = vec![Motion::Locked(-0.3); model.nq()];
    let ankle = model.coordinate("ankle_r").expect("ankle_r").0;
    motions[ankle] = Motion::Free { q0: 0.1, v0: 0.5 };
    assert_eq!(derivative_allocations(&model, motions, 1000), 0);
}

/// A model with couplings (mimic joints under two muscles): the joints' state, the projected
/// arms and the projected hybrid dynamics allocate nothing either.
#[test]
fn derivative_allocates_nothing_with_coupled_coordinates() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/dynamics/mimic_arm_muscles.xml");
    let model = musclesim::compile::load_files(&path, None, &LoadOptions::default())
        .expect("the mimic arm compiles")
        .0;
    assert_eq!(model.couplings.len(), 2);
    let mut motions = vec![Motion::Locked(0.2); model.nq()];
    motions[0] = Motion::Free { q0: 0.3, v0: 0.5 };
    motions[1] = Motion::Free { q0: 0.05, v0: -0.1 };
    assert_eq!(derivative_allocations(&model, motions, 1000), 0);
}

/// The grouped Jacobian of the locked case (two derivative calls per Jacobian) allocates
/// nothing either.
#[test]
fn grouped_jacobian_allocates_nothing() {
    let model = ankle();
    let mut cfg = RunConfig::new(&model, 1.0);
    cfg.motions = vec![Motion::Locked(0.1); model.nq()];
    cfg.excitations = vec![ExcitationFn::constant(0.7); model.muscles.len()];
    let mut sim = Simulator::new(&model, cfg).expect("simulator");
    let y = sim.initial_state().expect("initial state");
    let n = y.len();
    let mut dydt = vec![0.0; n];
    let mut jac = vec![0.0; n * n];
    let mut scratch = FiniteDifferenceScratch::new(n);
    sim.rhs(0.0, &y, &mut dydt).expect("derivative");
    sim.jacobian(0.0, &y, &dydt, &mut jac, &mut scratch)
        .expect("warm-up jacobian");
    let before = allocations();
    for i in 0..100 {
        let t = 1e-3 * i as f64;
        sim.rhs(t, &y, &mut dydt).expect("derivative");
        sim.jacobian(t, &y, &dydt, &mut jac, &mut scratch)
            .expect("jacobian");
    }
    assert_eq!(allocations() - before, 0);
    assert!(jac.iter().any(|x| *x != 0.0));
}

/// The synthetic wrap model (`tests/data/wrapping/`): cylinders, spheres, a quadrant, a
/// moving point and a wrap `range`.
fn wrap_arm() -> Model {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/wrapping");
    musclesim::compile::load_files(&dir.join("muscles.xml"), None, &LoadOptions::default())
        .expect("the wrap model loads")
        .0
}

/// The position stage on wrapped and moving paths allocates nothing, from the first call:
/// `Data::new` sizes every path's buffers, across postures where the wraps engage and let go.
#[test]
fn wrapped_position_stage_allocates_nothing_from_the_first_call() {
    let model = wrap_arm();
    let mut data = musclesim::model::Data::new(&model);
    let elbow = model.coordinate("elbow").expect("elbow").0;
    let mut q = vec![0.0; model.nq()];
    let before = allocations();
    let mut wrapped_lengths = 0.0;
    for i in 0..400 {
        q[elbow] = -2.4 + 0.012 * i as f64;
        musclesim::model::fwd_position(&model, &q, &mut data).expect("position stage");
        wrapped_lengths += data.lengths().iter().sum::<f64>();
    }
    assert_eq!(allocations() - before, 0);
    assert!(wrapped_lengths.is_finite() && wrapped_lengths > 0.0);
}

#[test]
fn derivative_allocates_nothing_on_wrapped_paths() {
    let model = wrap_arm();
    let mut motions = vec![Motion::Locked(0.2); model.nq()];
    let elbow = model.coordinate("elbow").expect("elbow").0;
    motions[elbow] = Motion::Free { q0: 0.3, v0: 0.5 };
    assert_eq!(derivative_allocations(&model, motions, 1000), 0);
}
