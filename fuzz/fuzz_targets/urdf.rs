//! Any bytes through the URDF loader: a value or a named error, never a panic; an accepted arm
//! builds an engine that steps.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(arm) = armlab::urdf::ArmDescription::from_urdf_str(text, "fuzz.urdf") {
        use armlab::plant::Plant;
        let mut p = armlab::plant::RapierPlant::new(&arm, 1e-3).expect("a validated arm builds");
        p.set_state(&armlab::plant::JointState::default());
        p.step(&nalgebra::Vector2::new(1.0, -1.0));
    }
});
