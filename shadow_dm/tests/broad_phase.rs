//! The ordering BSP and the tiling cube miss no interacting pair: every (occluder, receiver)
//! pair whose penumbra meets the receiver, found by testing all pairs, is among the tiling
//! cube's candidates, paired in the BSP's order or without one. Random scenes with a fixed
//! seed.

mod common;

use common::{config, scene_strategy};
use proptest::prelude::*;
use shadow_dm::{Scene, check_broad_phase};

/// Every interacting pair is a candidate; returns (interacting, candidates in order,
/// candidates without).
pub fn check_complete(scene: &Scene) -> (usize, usize, usize) {
    check_broad_phase(scene, 16)
}

proptest! {
    #![proptest_config(config(64, 0xb5b))]

    #[test]
    fn the_tiling_cube_finds_every_interacting_pair(desc in scene_strategy(10, 4.0, true, 0.4)) {
        let scene = Scene::try_new(&desc).unwrap();
        let (interacting, ordered, every) = check_complete(&scene);
        prop_assert!(ordered >= interacting);
        prop_assert!(every >= ordered);
    }
}
