//! The multibody hot paths allocate nothing on a prepared workspace (a counting global
//! allocator; one per test binary, hence a separate integration test).

use motioncore::multibody::derivatives::{self, DerivativesData};
use motioncore::multibody::{
    aba, centroidal, configuration, coriolis, crba, energy, frames, kinematics, rnea, urdf, Data,
    Model,
};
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

/// The arguments and results of every algorithm.
struct Bufs {
    v: Vec<f64>,
    a: Vec<f64>,
    tau: Vec<f64>,
    m: Vec<f64>,
    d1: Vec<f64>,
    d2: Vec<f64>,
    ag: Vec<f64>,
    q1: Vec<f64>,
    poses: Vec<f64>,
    fext: Vec<f64>,
}

impl Bufs {
    fn new(model: &Model) -> Self {
        let nv = model.nv();
        Self {
            v: vec![-0.2; nv],
            a: vec![0.5; nv],
            tau: vec![0.0; nv],
            m: vec![0.0; nv * nv],
            d1: vec![0.0; nv * nv],
            d2: vec![0.0; nv * nv],
            ag: vec![0.0; 6 * nv],
            q1: vec![0.0; model.nq()],
            poses: vec![0.0; 16 * model.frames().len()],
            fext: vec![0.1; 6 * model.nb()],
        }
    }
}

/// Every algorithm once on `model` (a fixed or floating base) at `q`.
fn run_all(model: &Model, data: &mut Data, deriv: &mut DerivativesData, q: &[f64], b: &mut Bufs) {
    let Bufs {
        v,
        a,
        tau,
        m,
        d1,
        d2,
        ag,
        q1,
        poses,
        fext,
    } = b;
    let (v, a, fext) = (&v[..], &a[..], &fext[..]);
    rnea::rnea(model, data, q, v, a, None, tau).unwrap();
    rnea::rnea_flat(model, data, q, v, a, Some(fext), tau).unwrap();
    rnea::gravity(model, data, q, tau).unwrap();
    rnea::nonlinear_effects(model, data, q, v, tau).unwrap();
    aba::aba(model, data, q, v, a, None, tau).unwrap();
    aba::aba_flat(model, data, q, v, a, Some(fext), tau).unwrap();
    crba::crba(model, data, q, m).unwrap();
    coriolis::coriolis_matrix(model, data, q, v, m).unwrap();
    kinematics::forward_kinematics(model, data, q).unwrap();
    kinematics::frame_poses(model, data, q, poses).unwrap();
    energy::kinetic_energy(model, data, q, v).unwrap();
    energy::potential_energy(model, data, q).unwrap();
    centroidal::center_of_mass(model, data, q).unwrap();
    centroidal::centroidal_momentum_matrix(model, data, q, ag).unwrap();
    centroidal::centroidal_momentum_rate(model, data, q, v, a).unwrap();
    configuration::integrate(model, q, v, 0.1, q1).unwrap();
    configuration::difference(model, q, q1, tau).unwrap();
    let f = model.frames().len() - 1;
    let mut j6 = [0.0; 6];
    frames::frame_jacobian(model, data, q, f, frames::Reference::World, ag).unwrap();
    frames::frame_velocity(model, data, q, v, f, frames::Reference::Local, &mut j6).unwrap();
    let r = frames::Reference::LocalWorldAligned;
    frames::frame_acceleration(model, data, q, v, Some(a), f, r, true, &mut j6, false).unwrap();
    derivatives::rnea_derivatives(model, deriv, q, v, a, d1, d2, m).unwrap();
    derivatives::aba_derivatives(model, deriv, q, v, a, d1, d2, m).unwrap();
}

#[test]
fn every_algorithm_allocates_nothing() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/two_link.urdf"
    ))
    .unwrap();
    let fixed = urdf::from_urdf_str(&text).unwrap();
    let heavy_base = text.replace(
        r#"<link name="base"/>"#,
        r#"<link name="base"><inertial><mass value="3"/>
        <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/></inertial></link>"#,
    );
    let floating = urdf::from_urdf_str_floating(&heavy_base).unwrap();
    for model in [fixed, floating] {
        let mut data = Data::new(&model);
        let mut deriv = DerivativesData::new(&model);
        let mut q = vec![0.3; model.nq()];
        if model.is_floating() {
            let n = (0.01f64 + 0.04 + 0.09 + 0.81).sqrt();
            q[3..7].copy_from_slice(&[0.1 / n, -0.2 / n, 0.3 / n, 0.9 / n]);
        }
        let mut bufs = Bufs::new(&model);
        let before = ALLOCS.load(Ordering::SeqCst);
        for _ in 0..10 {
            run_all(&model, &mut data, &mut deriv, &q, &mut bufs);
        }
        let after = ALLOCS.load(Ordering::SeqCst);
        assert_eq!(
            after - before,
            0,
            "the algorithms allocated {} times (floating base: {})",
            after - before,
            model.is_floating()
        );
    }
}
