//! A check that text meant for a person carries no Rust `Debug` output: struct syntax
//! (`RecorderAlert { path: … }`), `Some(…)`/`Ok(…)`/`Err(…)`, a variant with its payload
//! (`GaitSwitched(Uphill)`), or a CamelCase enum variant (`NotArmed`, `HoldingStand`). The tests run it
//! over the screen (every snapshot layout), the event texts and the `--json` outputs, so a `{:?}` that
//! reaches an operator fails CI.
//!
//! The NAO's own joint names (`LKneePitch`, LoLA's spelling, which operators know from the robot's
//! documentation), the IMU signals' short labels (`AngY`, `GyrX`) and a few product names are CamelCase
//! on purpose and allowed.

use protocol::JointId;

/// CamelCase words that are names (products, the key names `PgUp` and `PgDn`), not Rust variants.
const ALLOWED: [&str; 7] = [
    "LoLA",
    "DualSense",
    "DualShock",
    "PlayStation",
    "MacBook",
    "PgUp",
    "PgDn",
];

/// What a text shows of Rust's `Debug` formatting, and where.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DebugSyntax {
    /// The offending piece.
    pub found: String,
    /// Which rule it broke.
    pub rule: &'static str,
}

impl std::fmt::Display for DebugSyntax {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(formatter, "{} in `{}`", self.rule, self.found)
    }
}

fn is_allowed(word: &str) -> bool {
    ALLOWED.contains(&word)
        || JointId::ALL.iter().any(|joint| joint.name() == word)
        || super::imu::ImuSignal::ALL
            .iter()
            .any(|signal| signal.label() == word)
}

/// Whether `word` is CamelCase the way Rust variants are: an upper-case letter, lower-case letters, then
/// another upper-case letter (`NotArmed`, `HoldingStand`), not an acronym (`RTT`, `MCAP`) or a word.
fn is_camel_case(word: &str) -> bool {
    let characters: Vec<char> = word.chars().collect();
    let Some(first) = characters.first() else {
        return false;
    };
    if !first.is_ascii_uppercase() || !characters.iter().all(char::is_ascii_alphanumeric) {
        return false;
    }
    characters
        .windows(2)
        .any(|pair| pair[0].is_ascii_lowercase() && pair[1].is_ascii_uppercase())
}

/// The first piece of `Debug` syntax in `text`, if any.
pub fn find_debug_syntax(text: &str) -> Option<DebugSyntax> {
    let found = |piece: &str, rule| {
        Some(DebugSyntax {
            found: piece.to_owned(),
            rule,
        })
    };
    for wrapper in ["Some(", "Ok(", "Err(", "None)"] {
        if let Some(at) = text.find(wrapper) {
            return found(
                &text[at..text.len().min(at + 30)],
                "an Option or Result printed with {:?}",
            );
        }
    }
    let words: Vec<(usize, &str)> = text
        .char_indices()
        .filter(|(index, character)| {
            character.is_ascii_alphanumeric()
                && text[..*index]
                    .chars()
                    .next_back()
                    .is_none_or(|before| !before.is_ascii_alphanumeric() && before != '_')
        })
        .map(|(start, _)| {
            let end = text[start..]
                .find(|character: char| !character.is_ascii_alphanumeric() && character != '_')
                .map_or(text.len(), |length| start + length);
            (start, &text[start..end])
        })
        .collect();
    for (start, word) in words {
        let after = &text[start + word.len()..];
        let capitalised = word
            .chars()
            .next()
            .is_some_and(|first| first.is_ascii_uppercase());
        if capitalised && (after.starts_with(" { ") || after.starts_with(" {\n")) {
            return found(
                &text[start..text.len().min(start + word.len() + 20)],
                "a struct printed with {:?}",
            );
        }
        if capitalised
            && word.len() > 1
            && after.starts_with('(')
            && !word.chars().all(|c| c.is_ascii_uppercase())
        {
            return found(
                &text[start..text.len().min(start + word.len() + 20)],
                "a variant with its payload printed with {:?}",
            );
        }
        if is_camel_case(word) && !is_allowed(word) {
            return found(word, "a CamelCase Rust name (write the state in words)");
        }
    }
    None
}

/// Every string value in a JSON document that is written like a Rust enum variant rather than in
/// lower case (`"final_gait":"Flat"`), plus any [`find_debug_syntax`] finding in a string value.
pub fn find_debug_json(value: &serde_json::Value) -> Vec<String> {
    let mut problems = Vec::new();
    walk_json(value, "", &mut problems);
    problems
}

fn walk_json(value: &serde_json::Value, path: &str, problems: &mut Vec<String>) {
    match value {
        serde_json::Value::String(text) => {
            let bare_word = !text.is_empty() && text.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
            if bare_word && text.chars().next().is_some_and(|c| c.is_ascii_uppercase()) && !is_allowed(text) {
                problems.push(format!("{path}: \"{text}\" is an enum value not in lower case"));
            } else if let Some(syntax) = find_debug_syntax(text) {
                problems.push(format!("{path}: {syntax}"));
            }
        }
        serde_json::Value::Array(items) => {
            for (index, item) in items.iter().enumerate() {
                walk_json(item, &format!("{path}[{index}]"), problems);
            }
        }
        serde_json::Value::Object(fields) => {
            for (key, item) in fields {
                walk_json(item, &format!("{path}.{key}"), problems);
            }
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_every_kind_of_debug_text_from_the_issue() {
        for text in [
            "RecorderAlert { path: \"/tmp/x.mcap\", message: \"flush failed\" }",
            "walk refused: NotArmed",
            "agent: watchdog HoldingStand",
            "agent: GaitSwitched(Uphill)",
            "FinishReport { path: \"a\", stats: RecorderStats { queued: 2192 } }",
            "HipTerms { left_roll: TorsoRoll, … }",
            "estimate Some(0.8)",
        ] {
            assert!(find_debug_syntax(text).is_some(), "missed: {text}");
        }
    }

    #[test]
    fn lets_human_text_and_joint_names_through() {
        for text in [
            "agent: the robot is not armed",
            "hot LKneePitch 48°C",
            "agent: LoLA fault: socket closed",
            "RTT 3 ms/9 ms · loss 0.2% · MCAP 12.3 MB",
            "gait flat→uphill (terrain 88%)",
            "Not connected after 3 attempts, retrying: no route (os error 113)",
            "{ braces } in prose",
        ] {
            assert_eq!(find_debug_syntax(text), None, "{text}");
        }
    }

    #[test]
    fn json_enums_must_be_lower_case() {
        let bad = serde_json::json!({"final_gait": "Flat", "decisions": [{"decision": "uphill"}]});
        assert_eq!(
            find_debug_json(&bad),
            [".final_gait: \"Flat\" is an enum value not in lower case"]
        );
        let good = serde_json::json!({"final_gait": "flat", "log": "/tmp/a.mcap", "n": 3});
        assert!(find_debug_json(&good).is_empty());
    }
}
