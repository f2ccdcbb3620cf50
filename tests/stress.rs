//! The stability sweep at small N: never a NaN, the first-order scheme never raises the energy
//! at fixed E, every case ends completed or runaway.

use thinning::study::stress::{run, Sweep};

#[test]
fn the_sweep_is_stable() {
    let mut s = Sweep::full(8);
    s.steps = 6;
    let cases = run(&s).unwrap();
    assert!(cases.len() > 1000, "only {} cases", cases.len());
    for c in &cases {
        assert!(!c.non_finite, "NaN in {c:?}");
        assert!(c.worst_energy_rise <= 1e-10, "energy rose: {c:?}");
        assert!(c.status == "completed" || c.status == "runaway", "{c:?}");
    }
    // the sweep reaches both endings
    assert!(cases.iter().any(|c| c.status == "runaway"));
    assert!(cases.iter().any(|c| c.status == "completed"));
}
