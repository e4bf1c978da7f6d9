//! The hot paths allocate nothing: a model step on a prepared workspace, and a rollout's
//! inner loop (its allocations do not grow with the number of steps).

use motioncore::integrate::Integrator;
use motioncore::model::{step, workspace_len, Model};
use motioncore::models::{BicycleSteered, Drive, Pendulum, Unicycle};
use motioncore::noise::Gaussian;
use motioncore::rollout::{rollout, RolloutArgs, Rows};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static A: Counting = Counting;

fn count<F: FnOnce()>(f: F) -> usize {
    let before = ALLOCS.load(Ordering::SeqCst);
    f();
    ALLOCS.load(Ordering::SeqCst) - before
}

fn steps_allocate_nothing<M: Model>(m: &M, x: &[f64], u: &[f64]) {
    let mut ws = vec![0.0; workspace_len(m.nx(), m.nu())];
    let mut out = vec![0.0; m.nx()];
    let e = vec![0.0; m.ne()];
    for (_, integ) in Integrator::ALL {
        let n = count(|| {
            for _ in 0..100 {
                step(m, integ, x, u, &e, 0.01, &mut out, &mut ws);
            }
        });
        assert_eq!(n, 0, "{} {integ:?} allocated", m.name());
    }
}

#[test]
fn hot_paths_allocate_nothing() {
    steps_allocate_nothing(&Unicycle, &[0.0, 0.0, 0.1], &[1.0, 0.2]);
    steps_allocate_nothing(
        &Pendulum::new(1.0, 1.0, 9.81, 0.0).unwrap(),
        &[0.1, 0.0],
        &[0.0],
    );
    steps_allocate_nothing(
        &BicycleSteered::new(2.0, Drive::Rear).unwrap(),
        &[0.0, 0.0, 0.1, 0.2],
        &[1.0, 0.1],
    );

    // Small enough to stay on the calling thread (below the parallel threshold): rayon's
    // work splitting, and with it the number of per-worker scratch buffers, depends on
    // timing, which made the counts flaky under load.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let add = Gaussian::new("a", &[0.05, 0.0, 0.0, 0.0, 0.05, 0.0, 0.0, 0.0, 0.1], 3).unwrap();
    let allocs_for = |t: usize| {
        let u: Vec<f64> = (0..t).flat_map(|_| [1.0, 0.3]).collect();
        let mut out = vec![0.0; 16 * (t + 1) * 3];
        let args = RolloutArgs {
            x0: Rows::Shared(&[0.0, 0.0, 0.0]),
            inputs: Rows::Shared(&u),
            n: 16,
            steps: t,
            dt: 0.1,
            additive: Some(&add),
            disturbance: None,
            seed: 1,
            first_particle: 0,
        };
        pool.install(|| count(|| rollout(&Unicycle, Integrator::Rk4, &args, &mut out).unwrap()))
    };
    let (short, long) = (allocs_for(10), allocs_for(120));
    assert_eq!(
        short, long,
        "allocations grow with the number of steps: {short} vs {long}"
    );
}
