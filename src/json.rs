//! Reading the JSON files CoSMO Lab writes (gait files, plan files, results) as strictly as the
//! text formats: typed with serde, unknown fields refused where the format is ours, and every
//! error naming the file, the JSON path (`primitives.forward.params[3]`) and what was expected.
//! A UTF-8 byte-order mark is skipped.

use serde::de::DeserializeOwned;

/// A JSON file that is not what it should be.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {}{message}", if path.is_empty() { String::new() } else { format!("{path}: ") })]
pub struct JsonError {
    /// The file (or what is being read, "gait").
    pub file: String,
    /// Where in it: a JSON path (`vertices[6].parent`), "." for the whole document, empty when
    /// the message names the place itself.
    pub path: String,
    /// What is wrong and what was expected.
    pub message: String,
}

impl JsonError {
    /// An error at `path` of `file`.
    pub fn at(file: &str, path: impl Into<String>, message: impl Into<String>) -> JsonError {
        JsonError {
            file: file.to_string(),
            path: path.into(),
            message: message.into(),
        }
    }
}

/// Deserialise `text` as a `T`, naming `file` and the JSON path of the first problem.
pub fn read<T: DeserializeOwned>(text: &str, file: &str) -> Result<T, JsonError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut de = serde_json::Deserializer::from_str(text);
    let value = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        JsonError::at(file, path, e.into_inner().to_string())
    })?;
    de.end()
        .map_err(|e| JsonError::at(file, ".", e.to_string()))?;
    Ok(value)
}

/// Deserialise a JSON value found at `path` of `file` as a `T`.
pub fn read_value<T: DeserializeOwned>(
    value: &serde_json::Value,
    file: &str,
    path: &str,
) -> Result<T, JsonError> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let inner = e.path().to_string();
        let at = if inner == "." {
            path.to_string()
        } else {
            format!("{path}.{inner}")
        };
        JsonError::at(file, at, e.into_inner().to_string())
    })
}

/// Check that `x` is finite, naming its path.
pub fn finite(x: f64, file: &str, path: &str) -> Result<(), JsonError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(JsonError::at(
            file,
            path,
            format!("{x}, expected a finite number"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct T {
        a: Vec<u32>,
        b: Option<f64>,
    }

    #[test]
    fn errors_name_file_and_path() {
        let e = read::<T>(r#"{"a":[1,2,-3]}"#, "f.json").unwrap_err();
        assert_eq!((e.file.as_str(), e.path.as_str()), ("f.json", "a[2]"));
        assert!(
            e.to_string().starts_with("f.json: a[2]: invalid value"),
            "{e}"
        );
        let e = read::<T>(r#"{"a":[],"c":1}"#, "f.json").unwrap_err();
        assert!(e.message.contains("unknown field `c`"), "{e}");
        let e = read::<T>(r#"{"a":[]} x"#, "f.json").unwrap_err();
        assert_eq!(e.path, ".");
        assert!(read::<T>("\u{feff}{\"a\":[]}", "f.json").is_ok());
        let v = serde_json::json!({"a": "x"});
        let e = read_value::<T>(&v, "f.json", "learning.physics").unwrap_err();
        assert_eq!(e.path, "learning.physics.a");
        assert!(finite(f64::NAN, "f", "p").is_err() && finite(1.0, "f", "p").is_ok());
    }
}
