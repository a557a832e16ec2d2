//! "Did you mean …?" for a name that is not there. The rule is clap's for the CLI's own
//! options and values (`--algorithm gauss-sidel` suggests `gauss-seidel`): Jaro
//! similarity above 0.7 with strsim, the crate clap uses, so a misspelled component,
//! variable, connector, parameter, column or XML name gets the same hint as a misspelled
//! option. Every such hint of the master and the CLI comes from here.

/// The known name closest to `name`, when one is close enough (Jaro similarity > 0.7;
/// the first of equally close ones).
pub fn closest<'a>(name: &str, known: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let mut best: Option<(f64, &str)> = None;
    for candidate in known {
        let similarity = strsim::jaro(name, candidate);
        if similarity > 0.7 && best.is_none_or(|(b, _)| similarity > b) {
            best = Some((similarity, candidate));
        }
    }
    best.map(|(_, c)| c)
}

/// ` (did you mean "x"?)` for the [`closest`] known name, or nothing: appended to a
/// message that names what is missing.
pub fn did_you_mean<'a>(name: &str, known: impl IntoIterator<Item = &'a str>) -> String {
    closest(name, known)
        .map(|c| format!(" (did you mean {c:?}?)"))
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_close_name_is_suggested_and_a_far_one_is_not() {
        let known = ["fnn_enabled", "learning_rate", "route"];
        assert_eq!(closest("fnn_enable", known), Some("fnn_enabled"));
        assert_eq!(closest("learnig_rate", known), Some("learning_rate"));
        assert_eq!(closest("zzz", known), None);
        assert_eq!(
            did_you_mean("robt", ["robot", "terrain"]),
            " (did you mean \"robot\"?)"
        );
        assert_eq!(did_you_mean("x", ["robot"]), "");
    }
}
