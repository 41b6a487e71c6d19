//! SLICOT IB01AD example (1000 samples, m = l = 1, nobr = 15): PO-MOESP
//! chooses order 4 from the singular-value gap; singular values against
//! IB01AD.res; fit of the 4th-order model.

use nalgebra::DMatrix;
use sysid::{moesp, po_moesp, MoespOptions};

fn data() -> (DMatrix<f64>, DMatrix<f64>) {
    let text = include_str!("data/ib01ad.csv");
    let mut u = Vec::new();
    let mut y = Vec::new();
    for line in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let mut it = line.split(',');
        u.push(it.next().unwrap().trim().parse::<f64>().unwrap());
        y.push(it.next().unwrap().trim().parse::<f64>().unwrap());
    }
    assert_eq!(u.len(), 1000);
    (DMatrix::from_vec(1000, 1, u), DMatrix::from_vec(1000, 1, y))
}

/// IB01AD.res: the 15 singular values of SLICOT's MOESP (PO-MOESP) run.
const SLICOT_SV: [f64; 15] = [
    69.8841, 14.9963, 3.6675, 1.9677, 0.3000, 0.2078, 0.1651, 0.1373, 0.1133, 0.1059, 0.0856,
    0.0784, 0.0733, 0.0678, 0.0571,
];

#[test]
fn po_moesp_on_ib01ad_chooses_order_4() {
    let (u, y) = data();
    let r = po_moesp(&u, &y, &MoespOptions::new(15, 1.0)).unwrap();
    eprintln!("PO-MOESP singular values: {:?}", r.singular_values);
    assert_eq!(r.order, 4);
    // SLICOT prints 4 decimals: agreement to rounding.
    for (i, (a, b)) in r.singular_values.iter().zip(SLICOT_SV).enumerate() {
        assert!(
            (a - b).abs() <= 6e-5,
            "singular value {}: {a} vs IB01AD {b}",
            i + 1
        );
    }
    assert!(
        r.diagnostics.gap_ratio > 6.0,
        "gap s4/s5 = {}",
        r.diagnostics.gap_ratio
    );
    // Simulation fit of the 4th-order model (x0 by least squares).
    let c = sysid::compare(&r.model, &u, &y, None).unwrap();
    eprintln!(
        "IB01AD 4th-order PO-MOESP model: simulation fit {:.2} %, VAF {:.2} %, max |e| {:.4}",
        c.fit[0], c.vaf[0], c.max_abs_error[0]
    );
    // The raw record has offsets (u ≈ 4.9, y ≈ 4.8) that a linear model
    // without a constant term cannot carry: VAF (error mean removed) is high.
    assert!(c.vaf[0] > 95.0, "VAF {}", c.vaf[0]);
    // On the mean-removed record (MATLAB detrend) the same order comes out
    // and the simulation fit is reported and checked.
    let (ud, _) = sysid::detrend(&u);
    let (yd, _) = sysid::detrend(&y);
    let rd = po_moesp(&ud, &yd, &MoespOptions::new(15, 1.0)).unwrap();
    assert_eq!(rd.order, 4);
    let cd = sysid::compare(&rd.model, &ud, &yd, None).unwrap();
    eprintln!(
        "IB01AD detrended, 4th-order PO-MOESP: simulation fit {:.2} %, VAF {:.2} %",
        cd.fit[0], cd.vaf[0]
    );
    assert!(cd.fit[0] > 80.0, "fit {}", cd.fit[0]);
    assert!(
        statespace::is_stable(&r.model).unwrap(),
        "identified model stable"
    );
    // Plain MOESP on the same noisy data: other singular values, no clear
    // gap, and a biased 4th-order model (reported for the note only).
    let m = moesp(&u, &y, &MoespOptions::new(15, 1.0).order(4)).unwrap();
    eprintln!("MOESP singular values: {:?}", m.singular_values);
    let cm = sysid::compare(&m.model, &u, &y, None).unwrap();
    eprintln!(
        "IB01AD 4th-order MOESP model: simulation fit {:.2} %",
        cm.fit[0]
    );
}
