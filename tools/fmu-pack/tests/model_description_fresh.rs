//! The committed `modelDescription/<Model>.xml` (FMI 2.0) and
//! `modelDescription/fmi3/<Model>.xml` (FMI 3.0) files are what the code generates: a
//! reviewer reading them reads the real interface.

fn assert_fresh(path: std::path::PathBuf, generated: String) {
    let committed =
        std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        committed == generated,
        "{} is stale: run `cargo run --release -p fmu-pack` and commit the result",
        path.display()
    );
}

#[test]
fn committed_model_descriptions_are_fresh() {
    let dir = fmu_pack::workspace_root().join("modelDescription");
    for f in fmu_pack::fmus() {
        (f.check)().unwrap_or_else(|e| panic!("{}: {e}", f.identifier));
        let name = format!("{}.xml", f.identifier);
        assert_fresh(dir.join(&name), (f.model_description)());
        assert_fresh(dir.join("fmi3").join(&name), (f.model_description3)());
    }
}
