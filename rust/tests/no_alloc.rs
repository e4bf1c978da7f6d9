//! The multibody hot paths allocate nothing on a prepared workspace (a counting global
//! allocator; one per test binary, hence a separate integration test).

use motioncore::multibody::{aba::aba, crba::crba, rnea, urdf, Data};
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
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static A: Counting = Counting;

#[test]
fn rnea_aba_crba_allocate_nothing() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/two_link.urdf"
    ))
    .unwrap();
    let model = urdf::from_urdf_str(&text).unwrap();
    let n = model.nb();
    let mut data = Data::new(&model);
    let (q, qd, qdd) = (vec![0.3; n], vec![-0.2; n], vec![0.5; n]);
    let mut tau = vec![0.0; n];
    let mut m = vec![0.0; n * n];
    let fext = vec![0.1; 6 * n];
    let before = ALLOCS.load(Ordering::SeqCst);
    for _ in 0..10 {
        rnea::rnea(&model, &mut data, &q, &qd, &qdd, None, &mut tau).unwrap();
        rnea::rnea_flat(&model, &mut data, &q, &qd, &qdd, Some(&fext), &mut tau).unwrap();
        rnea::gravity(&model, &mut data, &q, &mut tau).unwrap();
        rnea::nonlinear_effects(&model, &mut data, &q, &qd, &mut tau).unwrap();
        aba(&model, &mut data, &q, &qd, &qdd, None, &mut tau).unwrap();
        crba(&model, &mut data, &q, &mut m).unwrap();
        motioncore::multibody::coriolis::coriolis_matrix(&model, &mut data, &q, &qd, &mut m)
            .unwrap();
        motioncore::multibody::kinematics::forward_kinematics(&model, &mut data, &q).unwrap();
    }
    let after = ALLOCS.load(Ordering::SeqCst);
    assert_eq!(
        after - before,
        0,
        "the hot paths allocated {} times",
        after - before
    );
}
