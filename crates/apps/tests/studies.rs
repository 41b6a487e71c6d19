//! End-to-end checks of the studies on short runs: the papers' claims as
//! assertions on metrics, and a report whose every figure exists and parses.

use apps::study::Context;

fn ctx(name: &str) -> Context {
    let dir = std::env::temp_dir().join(format!("tcm-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut c = Context::new(dir);
    c.quick = true;
    c
}

fn is_svg(path: &std::path::Path) -> bool {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    text.starts_with("<svg")
        && text.trim_end().ends_with("</svg>")
        && text.matches("<svg").count() == 1
}

#[test]
fn ddc_beats_ftsc_on_process_3_and_models_match() {
    let c = ctx("ddc");
    let out = apps::studies::ddc::run(&c).unwrap();
    let m = &out.metrics;
    let (ddc, ftsc) = (m.get("iae.ddc").unwrap(), m.get("iae.ftsc").unwrap());
    assert!(ddc < ftsc, "process 3 IAE: DDC {ddc} vs FTSC {ftsc}");
    for k in 1..=3 {
        let e = m.get(&format!("p{k}.model_step_max_err")).unwrap();
        assert!(e < 0.05, "process {k}: model step error {e}");
    }
    for f in &out.section.figures {
        assert!(is_svg(&c.out_dir.join(&f.file)), "{}", f.file.display());
    }
    std::fs::remove_dir_all(&c.out_dir).ok();
}

#[test]
fn report_references_only_existing_figures() {
    let c = ctx("report");
    let page = apps::run_report(&c).unwrap();
    let html = std::fs::read_to_string(&page).unwrap();
    let imgs = apps::report::image_sources(&html);
    assert!(!imgs.is_empty());
    for src in imgs {
        assert!(
            is_svg(&c.out_dir.join(&src)),
            "missing or broken figure {src}"
        );
    }
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(c.out_dir.join("metrics.json")).unwrap())
            .unwrap();
    assert!(metrics["ddc"]["iae"]["ddc"].is_number());
    std::fs::remove_dir_all(&c.out_dir).ok();
}
