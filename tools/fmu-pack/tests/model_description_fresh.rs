//! The committed `modelDescription/<Model>.xml` files are what the code generates: a
//! reviewer reading them reads the real interface.

#[test]
fn committed_model_descriptions_are_fresh() {
    let dir = fmu_pack::workspace_root().join("modelDescription");
    for f in fmu_pack::fmus() {
        (f.check)().unwrap_or_else(|e| panic!("{}: {e}", f.identifier));
        let path = dir.join(format!("{}.xml", f.identifier));
        let committed =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(
            committed == (f.model_description)(),
            "{} is stale: run `cargo run --release -p fmu-pack` and commit the result",
            path.display()
        );
    }
}
