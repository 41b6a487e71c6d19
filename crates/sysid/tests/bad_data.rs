//! Bad data gets named errors: too few samples for the block rows, NaN,
//! constant input (not persistently exciting), mismatched records, bad order.

use nalgebra::DMatrix;
use sysid::{moesp, mseq_input, po_moesp, Channel, Error, MoespOptions};

fn record(n: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    let u = mseq_input(n, 10, &[Channel::new(1.0)]).unwrap();
    let mut y = DMatrix::zeros(n, 1);
    for t in 1..n {
        y[(t, 0)] = 0.7 * y[(t - 1, 0)] + u[(t - 1, 0)];
    }
    (u, y)
}

#[test]
fn too_few_samples_for_block_rows() {
    let (u, y) = record(30);
    match moesp(&u, &y, &MoespOptions::new(20, 1.0)) {
        Err(Error::TooFewSamples {
            samples,
            block_rows,
            needed,
        }) => {
            assert_eq!((samples, block_rows), (30, 20));
            assert_eq!(needed, 2 * 20 + 19);
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        po_moesp(&u, &y, &MoespOptions::new(10, 1.0)),
        Err(Error::TooFewSamples { .. })
    ));
}

#[test]
fn nan_is_located() {
    let (u, mut y) = record(200);
    y[(57, 0)] = f64::NAN;
    match moesp(&u, &y, &MoespOptions::new(5, 1.0)) {
        Err(Error::NonFinite {
            what,
            sample,
            channel,
        }) => {
            assert_eq!((sample, channel), (57, 0));
            assert!(what.contains("output"));
        }
        other => panic!("{other:?}"),
    }
    let (mut u, y) = record(200);
    u[(3, 0)] = f64::INFINITY;
    assert!(matches!(
        po_moesp(&u, &y, &MoespOptions::new(5, 1.0)),
        Err(Error::NonFinite { sample: 3, .. })
    ));
}

#[test]
fn constant_input_is_not_persistently_exciting() {
    let (_, y) = record(300);
    let u = DMatrix::from_element(300, 1, 2.0);
    match moesp(&u, &y, &MoespOptions::new(8, 1.0)) {
        Err(Error::NotPersistentlyExciting { rank, required, .. }) => {
            assert_eq!(rank, 1);
            assert_eq!(required, 8);
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        po_moesp(&u, &y, &MoespOptions::new(8, 1.0)),
        Err(Error::NotPersistentlyExciting { .. })
    ));
    // A degree-3 M-sequence has period 7: rank 7 < 10 block rows.
    let short = mseq_input(300, 3, &[Channel::new(1.0)]).unwrap();
    assert!(matches!(
        sysid::check_pe(&short, 10, None),
        Err(Error::NotPersistentlyExciting {
            rank: 7,
            required: 10,
            ..
        })
    ));
    assert!(matches!(
        moesp(&short, &y, &MoespOptions::new(10, 1.0)),
        Err(Error::NotPersistentlyExciting { .. })
    ));
}

#[test]
fn mismatched_records_and_orders() {
    let (u, y) = record(200);
    let y2 = y.rows(0, 150).into_owned();
    assert!(matches!(
        moesp(&u, &y2, &MoespOptions::new(5, 1.0)),
        Err(Error::DimensionMismatch { .. })
    ));
    assert!(matches!(
        moesp(&u, &y, &MoespOptions::new(5, 1.0).order(9)),
        Err(Error::InvalidOrder { order: 9, max: 4 })
    ));
    assert!(matches!(
        moesp(&u, &y, &MoespOptions::new(5, 1.0).order(0)),
        Err(Error::InvalidOrder { .. })
    ));
    assert!(matches!(
        moesp(&u, &y, &MoespOptions::new(1, 1.0)),
        Err(Error::InvalidArgument { .. })
    ));
    assert!(matches!(
        moesp(&u, &y, &MoespOptions::new(5, -1.0)),
        Err(Error::StateSpace(_))
    ));
    let empty = DMatrix::zeros(200, 0);
    assert!(matches!(
        moesp(&empty, &y, &MoespOptions::new(5, 1.0)),
        Err(Error::InvalidArgument { .. })
    ));
}
