//! The scene loader meets garbage: it must answer with an error, never panic.

use armtwin::scene;
use proptest::prelude::*;

const SEED: &str = include_str!("../../scenes/seed.toml");

/// Parses `text`; the test fails on a panic, whatever the result.
fn parse(text: &str) -> Result<(), String> {
    scene::parse(text, "fuzz")
        .map(|_| ())
        .map_err(|e| e.to_string())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, .. ProptestConfig::default() })]

    #[test]
    fn truncated_scene_never_panics(cut in 0usize..SEED.len()) {
        let text: String = SEED.chars().take(cut).collect();
        let _ = parse(&text);
    }

    #[test]
    fn mutated_bytes_never_panic(edits in prop::collection::vec((0usize..SEED.len(), any::<u8>()), 1..8)) {
        let mut bytes = SEED.as_bytes().to_vec();
        for (i, b) in edits {
            bytes[i] = b;
        }
        if let Ok(text) = String::from_utf8(bytes) {
            let _ = parse(&text);
        }
    }

    #[test]
    fn swapped_values_never_panic(
        line in 0usize..80,
        value in prop_oneof![
            Just("\"text\"".to_string()),
            Just("true".to_string()),
            Just("1e308".to_string()),
            Just("-1e308".to_string()),
            Just("inf".to_string()),
            Just("-inf".to_string()),
            Just("nan".to_string()),
            Just("9223372036854775807".to_string()),
            Just("-9223372036854775808".to_string()),
            Just("[]".to_string()),
            Just("[1, 2, 3, 4, 5]".to_string()),
            Just("{ x = 1 }".to_string()),
            Just("1979-05-27T07:32:00Z".to_string()),
            any::<f64>().prop_map(|f| format!("{f:?}")),
            any::<i64>().prop_map(|i| i.to_string()),
        ],
    ) {
        let lines: Vec<&str> = SEED.lines().collect();
        let line = line % lines.len();
        let mut out = Vec::new();
        for (i, l) in lines.iter().enumerate() {
            match (i == line, l.split_once('=')) {
                (true, Some((key, _))) => out.push(format!("{key}= {value}")),
                _ => out.push(l.to_string()),
            }
        }
        let _ = parse(&out.join("\n"));
    }

    #[test]
    fn random_text_never_panics(text in "\\PC{0,400}") {
        let _ = parse(&text);
    }

    #[test]
    fn tomlish_text_never_panics(text in "[\\[\\]{}=a-z0-9.,\"' \n#-]{0,300}") {
        let _ = parse(&text);
    }
}

#[test]
fn deep_nesting_is_an_error_not_a_stack_overflow() {
    for depth in [100, 10_000, 200_000] {
        let arrays = format!("x = {}{}", "[".repeat(depth), "]".repeat(depth));
        assert!(parse(&arrays).unwrap_err().contains("nesting"));
        let tables = format!("x = {}{}", "{ a = ".repeat(depth), "}".repeat(depth));
        assert!(parse(&tables).is_err());
    }
}

#[test]
fn huge_numbers_are_rejected_with_the_field() {
    let text = SEED.replacen("forearm = 0.35", "forearm = 1e999", 1);
    assert!(parse(&text).is_err());
    let text = SEED.replacen("forearm = 0.35", "forearm = inf", 1);
    assert!(parse(&text).unwrap_err().contains("arm.forearm"));
}

#[test]
fn the_seed_scene_itself_parses() {
    parse(SEED).unwrap();
}
