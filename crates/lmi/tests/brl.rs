//! Bounded real lemma vs statespace's level-set `hinf_norm`.

use lmi::{hinf_norm_lmi, Error};
use nalgebra::DMatrix;
use proptest::prelude::*;
use statespace::testing::{stable_system, Dims};
use statespace::{hinf_norm, StateSpace, TimeDomain};

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-12)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn brl_equals_hinf_norm_continuous(sys in stable_system(Dims::new((1, 6), (1, 3), (1, 3)), TimeDomain::Continuous)) {
        let want = hinf_norm(&sys).unwrap().value;
        let got = hinf_norm_lmi(&sys).unwrap();
        prop_assert!(rel(got.value, want) < 1e-5, "BRL {} vs hinf_norm {} (rel {:e})", got.value, want, rel(got.value, want));
    }

    #[test]
    fn brl_equals_hinf_norm_discrete(sys in stable_system(Dims::new((1, 6), (1, 3), (1, 3)), TimeDomain::Discrete { ts: 0.1 })) {
        let want = hinf_norm(&sys).unwrap().value;
        let got = hinf_norm_lmi(&sys).unwrap();
        prop_assert!(rel(got.value, want) < 1e-5, "BRL {} vs hinf_norm {} (rel {:e})", got.value, want, rel(got.value, want));
    }
}

#[test]
fn first_order_lag_by_hand() {
    // G(s) = 3/(s + 2): ‖G‖∞ = G(0) = 1.5. Discrete G(z) = 0.5/(z − 0.5):
    // peak at z = 1, 0.5/0.5 = 1.
    let g = StateSpace::new(
        DMatrix::from_element(1, 1, -2.0),
        DMatrix::from_element(1, 1, 3.0),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::zeros(1, 1),
    )
    .unwrap();
    assert!(rel(hinf_norm_lmi(&g).unwrap().value, 1.5) < 1e-7);
    let gd = StateSpace::new_discrete(
        DMatrix::from_element(1, 1, 0.5),
        DMatrix::from_element(1, 1, 0.5),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::zeros(1, 1),
        0.1,
    )
    .unwrap();
    assert!(rel(hinf_norm_lmi(&gd).unwrap().value, 1.0) < 1e-7);
}

#[test]
fn unstable_model_is_an_error() {
    let g = StateSpace::new(
        DMatrix::from_element(1, 1, 0.5),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::zeros(1, 1),
    )
    .unwrap();
    assert!(matches!(hinf_norm_lmi(&g), Err(Error::Unstable { .. })));
}
