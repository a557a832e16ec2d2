//! The committed `docs/VARIABLES.md` is what the declarations generate: the table of every
//! FMU's variables and parameters that the README links is the real interface.

#[test]
fn committed_variable_table_is_fresh() {
    let fmus = fmu_pack::fmus();
    let path = fmu_pack::workspace_root().join(fmu_pack::variables_doc::PATH);
    let committed =
        std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        committed == fmu_pack::variables_doc::render(&fmus),
        "{} is stale: run `cargo run --release -p fmu-pack` and commit the result",
        path.display()
    );
}

#[test]
fn the_table_lists_every_variable_of_every_fmu() {
    let fmus = fmu_pack::fmus();
    let table = fmu_pack::variables_doc::render(&fmus);
    for f in &fmus {
        assert!(
            table.contains(&format!("\n## {}\n", f.identifier)),
            "{}",
            f.identifier
        );
        // One row per ScalarVariable of the modelDescription, in its order, between this
        // FMU's heading and the next.
        let section = table
            .split(&format!("\n## {}\n", f.identifier))
            .nth(1)
            .unwrap();
        let section = section.split("\n## ").next().unwrap();
        let rows: Vec<&str> = section
            .lines()
            .filter(|l| l.starts_with("| ") && !l.starts_with("| name |"))
            .map(|l| l[2..].split(" | ").next().unwrap())
            .collect();
        let described: Vec<String> = (f.model_description)()
            .lines()
            .filter_map(|l| l.trim().strip_prefix("<ScalarVariable name=\""))
            .map(|l| l.split('"').next().unwrap().to_owned())
            .collect();
        assert!(
            !described.is_empty(),
            "{}: no ScalarVariable found",
            f.identifier
        );
        assert_eq!(rows, described, "{}", f.identifier);
        // Every row has the header's nine columns (a `|` in a description is escaped).
        for l in section.lines().filter(|l| l.starts_with('|')) {
            let cells = l.replace("\\|", "").matches('|').count();
            assert_eq!(cells, 10, "{}: {l}", f.identifier);
        }
    }
}
