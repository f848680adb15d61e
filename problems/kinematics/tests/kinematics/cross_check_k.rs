//! Forward kinematics and Jacobian against the `k` crate on the same URDF
//! files. `k` uses other nalgebra and urdf-rs versions, so it loads the files
//! itself and results are compared entry by entry.

use mpc_kinematics::Chain;

use crate::support::{max_abs, mixed_chain, pose, random_q, rng, MIXED_URDF_PATH, PANDA_URDF_PATH};

const TOLERANCE: f64 = 1e-9;
const SAMPLES: usize = 200;

/// `k`'s serial chain from the URDF's root link to `tip`.
fn k_serial_chain(path: &str, tip: &str) -> k::SerialChain<f64> {
    let tree = k::Chain::<f64>::from_urdf_file(path).expect("k loads the URDF");
    let end = tree.find_link(tip).expect("tip link exists in k's tree");
    k::SerialChain::from_end(end)
}

fn cross_check(chain: &Chain, k_chain: &k::SerialChain<f64>, seed: u64) {
    assert_eq!(k_chain.dof(), chain.dof());
    let mut ws = chain.workspace();
    let mut rng = rng(seed);
    for _ in 0..SAMPLES {
        let q = random_q(chain, &mut rng);
        let (p, r) = pose(chain, &mut ws, &q);
        k_chain
            .set_joint_positions(&q)
            .expect("q is within k's limits");
        let k_end = k_chain.end_transform();
        let k_rotation = k_end.rotation.to_rotation_matrix();
        let k_jacobian = k::jacobian(k_chain);
        let mut errors = Vec::new();
        for i in 0..3 {
            errors.push(p[i] - k_end.translation.vector[i]);
            for j in 0..3 {
                errors.push(r[(i, j)] - k_rotation[(i, j)]);
            }
        }
        for row in 0..6 {
            for column in 0..chain.dof() {
                errors.push(ws.jacobian()[(row, column)] - k_jacobian[(row, column)]);
            }
        }
        let error = max_abs(errors);
        assert!(error < TOLERANCE, "q = {q:?}: error {error:e}");
    }
}

#[test]
fn panda_agrees_with_k() {
    let chain = Chain::panda();
    cross_check(&chain, &k_serial_chain(PANDA_URDF_PATH, "panda_link8"), 20);
}

#[test]
fn mixed_chain_agrees_with_k() {
    let chain = mixed_chain("world", "flange");
    cross_check(&chain, &k_serial_chain(MIXED_URDF_PATH, "flange"), 21);
}

#[test]
fn mixed_chain_to_a_middle_link_agrees_with_k() {
    let chain = mixed_chain("world", "link5");
    cross_check(&chain, &k_serial_chain(MIXED_URDF_PATH, "link5"), 22);
}
