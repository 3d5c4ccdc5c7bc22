//! The control tick allocates nothing after the first tick (a counting global allocator; this
//! file is its own test binary): with a fixed contact set, on a strict hierarchy, and through a
//! stepping trial's contact switches (the stepper's tick included).
//!
//! Only the thread that armed the counter is counted: the test harness's own thread formats and
//! prints the other tests' results concurrently, and its allocations are not the tick's.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

struct Counting;

static COUNT: AtomicUsize = AtomicUsize::new(0);
static TRACE: AtomicBool = AtomicBool::new(false);

/// Counts an allocation on an armed thread (with `ALLOC_TRACE` set, the first one's backtrace is
/// printed, uncounted).
fn count() {
    if armed() {
        COUNT.fetch_add(1, Ordering::Relaxed);
        if TRACE.load(Ordering::Relaxed) && COUNT.load(Ordering::Relaxed) == 1 {
            arm(false);
            eprintln!("{}", std::backtrace::Backtrace::force_capture());
            arm(true);
        }
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

thread_local! {
    /// Whether this thread's allocations are counted (a `const` cell: reading it never allocates).
    static ARMED_HERE: Cell<bool> = const { Cell::new(false) };
}

/// Arms or disarms the counter for the calling thread only.
fn arm(on: bool) {
    ARMED_HERE.with(|a| a.set(on));
}

/// Whether the calling thread's allocations are counted (false while its thread-locals are torn
/// down).
fn armed() -> bool {
    ARMED_HERE.try_with(|a| a.get()).unwrap_or(false)
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The counter is global: the tests of this binary take turns.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Allocations over 200 ticks of a standing biped after two warm-up ticks, each tick with the
/// disturbance observer's update before it (its known force from the last command and the QP's
/// forces as the measured ones), and how many of the ticks the active set settled.
fn allocations_over_200_ticks(active_set: bool) -> (usize, usize) {
    let robot = robots::Robot::builtin("biped").unwrap();
    let q0 = robot.standing_configuration();
    let mut ctrl = wbc::lab::scenario::balance_controller(&robot, q0.as_slice(), 1e-3).unwrap();
    ctrl.settings.active_set = active_set;
    let mut q = q0.clone();
    let v = nalgebra::DVector::from_element(robot.model.nv, 0.01);
    // First tick builds the QP (allocates); a second one warms any lazily sized buffer.
    ctrl.step(q.as_slice(), v.as_slice()).unwrap();
    ctrl.step(q.as_slice(), v.as_slice()).unwrap();
    let nv = robot.model.nv;
    let mut observer = wbc::estimation::MomentumObserver::new(nv, 100.0).unwrap();
    let mut known = nalgebra::DVector::zeros(nv);
    let mut forces = ctrl.command().forces.clone();
    TRACE.store(std::env::var_os("ALLOC_TRACE").is_some(), Ordering::SeqCst);
    COUNT.store(0, Ordering::SeqCst);
    arm(true);
    let mut settled = 0;
    for k in 0..200 {
        q[7] = q0[7] + 1e-4 * k as f64;
        forces.copy_from_slice(&ctrl.command().forces);
        ctrl.known_generalized_force(ctrl.command().tau.as_slice(), &forces, &mut known);
        let r = observer
            .update(ctrl.data(), v.as_slice(), known.as_slice(), 1e-3)
            .unwrap();
        ctrl.set_external_force(r.as_slice()).unwrap();
        let cmd = ctrl.step(q.as_slice(), v.as_slice()).unwrap();
        assert!(cmd.status.is_solved());
        settled += (cmd.stats.path == wbc::SolvePath::ActiveSet) as usize;
    }
    arm(false);
    (COUNT.load(Ordering::SeqCst), settled)
}

/// Allocations in 200 ticks of Talos's default tasks split into three strict levels
/// (`wbc::lab::tick_bench::split_into_levels`), along a push recovery's sensed states, after
/// two warm-up ticks; and how many of the ticks the active set settled on every level.
fn hierarchy_allocations_over_200_ticks() -> (usize, usize) {
    let robot = robots::Robot::builtin("talos").unwrap();
    let q0 = robot.standing_configuration();
    let mut ctrl = wbc::lab::scenario::balance_controller(&robot, q0.as_slice(), 1e-3).unwrap();
    wbc::lab::tick_bench::split_into_levels(&mut ctrl, 3).unwrap();
    let states = wbc::lab::states::push_trial_states(&robot, 100.0, 760).unwrap();
    for (q, v) in &states[..2] {
        ctrl.step(q.as_slice(), v.as_slice()).unwrap();
    }
    TRACE.store(std::env::var_os("ALLOC_TRACE").is_some(), Ordering::SeqCst);
    COUNT.store(0, Ordering::SeqCst);
    arm(true);
    let mut settled = 0;
    // The recovery from the push (100 N from 0.3 s for 0.1 s), from 0.56 s, where the active
    // set settles every level of every tick (during the push up to 26 ticks of 200 have a level
    // it does not settle, which then go to clarabel and its own allocation).
    for (q, v) in &states[560..760] {
        let cmd = ctrl.step(q.as_slice(), v.as_slice()).unwrap();
        assert!(cmd.status.is_solved());
        settled += (cmd.stats.path == wbc::SolvePath::ActiveSet) as usize;
    }
    arm(false);
    (COUNT.load(Ordering::SeqCst), settled)
}

/// A stepping trial on the plant, tick by tick as `wbc::lab::trial::run_trial` runs it: the
/// biped pushed forward at 1.5 × its finite-push 0-step bound from 0.5 s for 0.1 s, the
/// stepper's tick (`StepperLoop::update`: the feet's loads from the plant, then the stepper) and
/// the controller's counted (the plant's step and `sense()`, which returns new vectors, not).
/// Returns the allocations on the ticks the active set settled and on those it did not, the number of
/// each, the contact-switch ticks (the point count changed) and whether they all settled, and
/// the steps taken.
fn stepping_allocations() -> (usize, usize, usize, usize, usize, bool, usize) {
    use wbc::lab::trial::{trial_plant, StepperLoop};
    let robot = robots::Robot::builtin("biped").unwrap();
    let q0 = robot.standing_configuration();
    let dt = 1e-3;
    let mut ctrl = wbc::lab::scenario::balance_controller(&robot, q0.as_slice(), dt).unwrap();
    let opts = wbc::lab::tick_bench::stepping_trial(&robot);
    let mut plant = trial_plant(&robot, q0.as_slice(), &opts, dt).unwrap();
    let mut stepping = StepperLoop::new(&robot, &mut ctrl, &plant, opts.stepper).unwrap();
    let (mut on_active_set, mut on_clarabel, mut settled, mut unsettled) = (0, 0, 0, 0);
    let (mut switches, mut switches_settled) = (0, true);
    let mut points = ctrl.contacts().iter().map(|c| c.n_points()).sum::<usize>();
    TRACE.store(std::env::var_os("ALLOC_TRACE").is_some(), Ordering::SeqCst);
    for tick in 0..2500 {
        let (q, v) = plant.sense();
        COUNT.store(0, Ordering::SeqCst);
        arm(tick >= 2);
        stepping.update(&mut ctrl, &plant).unwrap();
        let cmd = ctrl.step(q.as_slice(), v.as_slice()).unwrap();
        arm(false);
        let n = COUNT.load(Ordering::SeqCst);
        assert!(cmd.status.is_solved(), "tick {tick}: {:?}", cmd.status);
        let active_set = cmd.stats.path == wbc::SolvePath::ActiveSet;
        if cmd.forces.len() != points {
            switches += 1;
            switches_settled &= active_set;
            points = cmd.forces.len();
        }
        if tick >= 2 {
            if active_set {
                (on_active_set, settled) = (on_active_set + n, settled + 1);
            } else {
                (on_clarabel, unsettled) = (on_clarabel + n, unsettled + 1);
            }
        }
        let tau = cmd.tau.clone();
        plant.step(tau.as_slice()).unwrap();
        assert!(plant.fallen().is_none(), "fell at tick {tick}");
    }
    let steps = stepping.stepper().steps().len();
    (
        on_active_set,
        on_clarabel,
        settled,
        unsettled,
        switches,
        switches_settled,
        steps,
    )
}

#[test]
fn stepping_does_not_allocate() {
    let _turn = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // The stepper breaks a foot's contact (its force ramp), restores its parked swing task,
    // makes the contact again at touchdown (`Controller::restore_contact`), and the stacked
    // problem takes back the buffers of the contact sets it has seen: nothing allocates on an
    // active-set tick, the two contact switches included; a tick the active set leaves to
    // clarabel adds clarabel's own per-solve allocation and no more (measured: 1 of 2,498 ticks
    // goes to clarabel, the touchdown's, on the standing contact set whose clarabel program the
    // setup built: `Controller::solve` prepares each level's program at its first tick).
    let (n, n_clarabel, settled, unsettled, switches, switches_settled, steps) =
        stepping_allocations();
    assert_eq!(steps, 1, "one step");
    assert_eq!(switches, 2, "lift-off and touchdown");
    assert!(
        switches_settled,
        "the active set settles both contact switches"
    );
    assert!(settled >= 2490, "{settled} ticks settled");
    assert_eq!(
        n, 0,
        "{n} allocations in {settled} active-set stepping ticks"
    );
    let floor = bare_clarabel_allocations_per_solve();
    assert!(
        n_clarabel <= unsettled * (floor + 1),
        "{n_clarabel} allocations in {unsettled} clarabel ticks"
    );
}

#[test]
fn control_tick_does_not_allocate_after_the_first() {
    let _turn = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // The active-set tick (the default path) allocates nothing at all, on one level and on a
    // strict hierarchy of three (each level its own active set).
    let (n, settled) = allocations_over_200_ticks(true);
    assert_eq!(settled, 200, "the active set settles these standing ticks");
    assert_eq!(n, 0, "{n} allocations in 200 active-set ticks");
    let (n, settled) = hierarchy_allocations_over_200_ticks();
    assert_eq!(
        settled, 200,
        "the active set settles every level of these ticks"
    );
    assert_eq!(n, 0, "{n} allocations in 200 three-level active-set ticks");
    // The clarabel tick: clarabel 0.11 itself allocates in every `solve()` (its internal timers
    // drop and rebuild a nested hash map: clarabel/src/timers, `InnerTimer::reset` clears child
    // timers). Measure that floor on a bare clarabel re-solve and require the tick to add nothing.
    let (n, settled) = allocations_over_200_ticks(false);
    assert_eq!(settled, 0);
    let floor = bare_clarabel_allocations_per_solve();
    assert!(floor <= 1, "clarabel's own allocations per solve: {floor}");
    assert_eq!(
        n,
        200 * floor,
        "{n} allocations in 200 clarabel ticks; clarabel alone makes {floor} per solve"
    );
}

fn bare_clarabel_allocations_per_solve() -> usize {
    use clarabel::algebra::CscMatrix;
    use clarabel::solver::{DefaultSolver, IPSolver, SupportedConeT};
    let p = CscMatrix::new(2, 2, vec![0, 1, 2], vec![0, 1], vec![1.0, 1.0]);
    let a = CscMatrix::new(2, 2, vec![0, 1, 2], vec![0, 1], vec![1.0, 1.0]);
    let settings = wbc::solvers::conic::clarabel_settings(&Default::default());
    let mut s = DefaultSolver::new(
        &p,
        &[1.0, -1.0],
        &a,
        &[1.0, 1.0],
        &[SupportedConeT::NonnegativeConeT(2)],
        settings,
    )
    .unwrap();
    s.solve();
    s.solve();
    let q = vec![0.5, -0.5];
    COUNT.store(0, Ordering::SeqCst);
    arm(true);
    for _ in 0..200 {
        s.update_q(&q).unwrap();
        s.solve();
    }
    arm(false);
    COUNT.load(Ordering::SeqCst) / 200
}

#[test]
fn the_counter_counts_the_armed_thread_only() {
    let _turn = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    COUNT.store(0, Ordering::SeqCst);
    arm(true);
    let here = std::hint::black_box(vec![1u8; 64]);
    arm(false);
    assert_eq!(here.len(), 64);
    assert_eq!(
        COUNT.load(Ordering::SeqCst),
        1,
        "an allocation on the armed thread counts"
    );
    // Another thread allocates while this one is armed (spawned before arming; the barrier's
    // waits do not allocate): not counted.
    let barrier = std::sync::Barrier::new(2);
    std::thread::scope(|s| {
        let other = s.spawn(|| {
            barrier.wait();
            let v = std::hint::black_box(vec![2u8; 64]);
            barrier.wait();
            v.len()
        });
        COUNT.store(0, Ordering::SeqCst);
        arm(true);
        barrier.wait();
        barrier.wait();
        arm(false);
        assert_eq!(
            COUNT.load(Ordering::SeqCst),
            0,
            "another thread's allocation is not counted"
        );
        assert_eq!(other.join().unwrap(), 64);
    });
}

/// Issue 16's "zero allocations on every path", the relaxed problem's: an infeasible stance (the
/// biped with μ = 0.01 and 2 % of its torque limits: no motion holds the feet, so every tick is
/// relaxed; `tests/relaxed.rs`) ticked in place. Its first relaxed tick goes to clarabel, whose
/// solution is the relaxed active set's guess; every tick after it is settled by that active
/// set, which allocates nothing (its work space was sized by the guess; the relaxed amounts and
/// the status are plain values). What such a tick does allocate is clarabel's: the hard problem
/// is found infeasible by clarabel (the active set cannot certify infeasibility), one allocation
/// per solve (`bare_clarabel_allocations_per_solve`), and nothing more.
#[test]
fn a_relaxed_tick_by_the_active_set_does_not_allocate() {
    let _turn = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let mut robot = robots::Robot::builtin("biped").unwrap();
    for c in &mut robot.config.contacts {
        c.friction = 0.01;
    }
    let q0 = robot.standing_configuration();
    let mut ctrl = wbc::lab::scenario::balance_controller(&robot, q0.as_slice(), 1e-3).unwrap();
    let limits: Vec<f64> = ctrl.torque_limits().iter().map(|t| 0.02 * t).collect();
    ctrl.set_torque_limits(&limits).unwrap();
    ctrl.settings.relaxation.max_slack = f64::INFINITY;
    let v = vec![0.0; robot.model.nv];
    for _ in 0..2 {
        ctrl.step(q0.as_slice(), &v).unwrap();
    }
    COUNT.store(0, Ordering::SeqCst);
    arm(true);
    let mut settled = 0;
    for _ in 0..50 {
        let cmd = ctrl.step(q0.as_slice(), &v).unwrap();
        assert!(
            matches!(cmd.status, wbc::Status::Relaxed { .. }),
            "{:?}",
            cmd.status
        );
        settled += (cmd.stats.path == wbc::SolvePath::ActiveSet) as usize;
    }
    arm(false);
    let n = COUNT.load(Ordering::SeqCst);
    assert_eq!(settled, 50, "the relaxed active set settles these ticks");
    let floor = bare_clarabel_allocations_per_solve();
    assert_eq!(
        n,
        50 * floor,
        "{n} allocations in 50 relaxed active-set ticks; clarabel's verdict on the hard \
         problem makes {floor} per tick"
    );
}
