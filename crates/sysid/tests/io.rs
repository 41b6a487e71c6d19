//! CSV I/O data and JSON model files: round trips and named errors.

use nalgebra::{dmatrix, DMatrix};
use statespace::{SignalNames, StateSpace};
use sysid::{model_from_json, model_to_json, read_csv_str, write_csv_string, Error};

#[test]
fn csv_round_trip_with_names() {
    let names = vec!["gap".to_string(), "speed".to_string(), "h1".to_string()];
    let data = DMatrix::from_fn(5, 3, |i, j| (i as f64 + 0.1) * (j as f64 - 1.3) / 7.0);
    let s = write_csv_string(&names, &data).unwrap();
    let t = read_csv_str(&s, "mem.csv").unwrap();
    assert_eq!(t.names, names);
    assert_eq!(t.data, data, "full precision round trip");
    let y = t.columns(&["h1", "gap"]).unwrap();
    assert_eq!(y.column(0), data.column(2));
    assert!(t.columns(&["nope"]).is_err());
}

#[test]
fn csv_errors_name_line_and_column() {
    let text = "# comment\nu,y\n1,2\n3\n";
    match read_csv_str(text, "a.csv") {
        Err(Error::WrongColumnCount {
            line,
            expected,
            got,
            ..
        }) => {
            assert_eq!((line, expected, got), (4, 2, 1));
        }
        other => panic!("{other:?}"),
    }
    match read_csv_str("u,y\n1,2\n3,NaN\n", "b.csv") {
        Err(Error::Parse { line, column, .. }) => {
            assert_eq!(line, 3);
            assert_eq!(column, "y");
        }
        other => panic!("{other:?}"),
    }
    match read_csv_str("u,y\n1,abc\n", "c.csv") {
        Err(Error::Parse {
            line,
            column,
            detail,
            ..
        }) => {
            assert_eq!((line, column.as_str()), (2, "y"));
            assert!(detail.contains("abc"));
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        sysid::read_csv("/nonexistent/x.csv"),
        Err(Error::Io { .. })
    ));
    let names = vec!["a".to_string()];
    assert!(write_csv_string(&names, &DMatrix::zeros(2, 2)).is_err());
    assert!(write_csv_string(&names, &DMatrix::from_element(1, 1, f64::NAN)).is_err());
}

#[test]
fn json_model_round_trip() {
    let g = StateSpace::new_discrete(
        dmatrix![0.9959, 0.100035; 4.7445e-3, 0.88389],
        dmatrix![3.9847e-2, 1.19126e-5; -4.61069e-2, -1.379e-5],
        dmatrix![0.46545, -0.59007; 0.53436, 0.4617],
        dmatrix![-7.4619e-5, -4.0158e-8; -3.4222e-7, -2.3147e-10],
        0.002,
    )
    .unwrap()
    .with_names(SignalNames {
        inputs: vec!["gap".into(), "speed".into()],
        outputs: vec!["h1".into(), "tb2".into()],
        states: vec![],
    })
    .unwrap();
    let s = model_to_json(&g).unwrap();
    let h = model_from_json(&s).unwrap();
    assert_eq!(h, g);
    let c = StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0]).unwrap();
    assert_eq!(model_from_json(&model_to_json(&c).unwrap()).unwrap(), c);
    assert!(matches!(model_from_json("{"), Err(Error::Json(_))));
    let bad = s.replace("\"ts\": 0.002", "\"ts\": -1.0");
    assert!(model_from_json(&bad).is_err());
}
