//! A shard's part, read back: what it computed and the header that says which study it belongs
//! to. Maps and tolerance studies write their parts alike (`study_report`, `tolerance_report`)
//! and `merge` checks them alike: a digest over the file, the program version and the fields that
//! define the study (the command only names what is left to run).

use serde_json::Value;

/// A part as read back: its content (`body`: a map, or a tolerance study's rows), the program
/// version that wrote it, its command, and the fields that define the study (for naming a
/// difference).
#[derive(Clone, Debug)]
pub struct Part<T> {
    pub body: T,
    pub version: String,
    pub command: Vec<String>,
    pub definition: Value,
}

impl<T> Part<T> {
    /// The first field that defines the study and differs between `self` and `other`, with both
    /// values: `mhb.tol: 0.001 and 0.0001`.
    pub fn difference(&self, other: &Part<T>) -> Option<String> {
        first_difference(&self.definition, &other.definition, "")
    }

    /// The definition's digest: equal for the parts of one study.
    pub fn definition_digest(&self) -> String {
        digest(&self.definition)
    }

    /// `body` with the part's command (read from its JSON `v`) and its defining fields (`keys`,
    /// taken out of `v`).
    pub(crate) fn take(
        body: T,
        version: String,
        v: &mut Value,
        keys: impl IntoIterator<Item = String>,
    ) -> Result<Part<T>, String> {
        let command = v["command"]
            .as_array()
            .map(|a| {
                a.iter()
                    .filter_map(|s| s.as_str().map(str::to_string))
                    .collect()
            })
            .unwrap_or_default();
        let m = v.as_object_mut().ok_or("not a JSON object")?;
        let definition = Value::Object(
            keys.into_iter()
                .filter_map(|k| m.remove(&k).map(|f| (k, f)))
                .collect(),
        );
        Ok(Part {
            body,
            version,
            command,
            definition,
        })
    }
}

/// A part file's digest: FNV-1a (64 bits) of its JSON without the digest, in hex. It catches a
/// part edited by hand or damaged in transfer (a changed cell would move the best cell without
/// a word), not a forger who computes it again.
pub(crate) fn digest(part: &Value) -> String {
    let h = part
        .to_string()
        .bytes()
        .fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        });
    format!("{h:016x}")
}

/// Adds a part's digest to its JSON object `m` (the digest of `m` as it stands).
pub(crate) fn seal(m: &mut serde_json::Map<String, Value>) {
    let d = digest(&Value::Object(m.clone()));
    m.insert("digest".into(), d.into());
}

/// Takes the digest out of a part's JSON and checks it against the rest; `missing` says why
/// where there is none.
pub(crate) fn check_digest(v: &mut Value, missing: &str) -> Result<(), String> {
    let said = v
        .as_object_mut()
        .and_then(|m| m.remove("digest"))
        .ok_or_else(|| missing.to_string())?;
    if said.as_str() != Some(digest(v).as_str()) {
        return Err(
            "its contents do not match its digest: the part was edited or damaged; compute the \
             shard again"
                .into(),
        );
    }
    Ok(())
}

/// The first path where `a` and `b` differ, with both values (`at` the path so far).
fn first_difference(a: &Value, b: &Value, at: &str) -> Option<String> {
    let join = |k: &str| match at {
        "" => k.to_string(),
        _ => format!("{at}.{k}"),
    };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter().find_map(|k| {
                first_difference(
                    x.get(k).unwrap_or(&Value::Null),
                    y.get(k).unwrap_or(&Value::Null),
                    &join(k),
                )
            })
        }
        _ if a == b => None,
        _ => Some(format!("{at}: {a} and {b}")),
    }
}
