//! Dotted scene keys (`contact.k_n`, `inlets.0.velocity`): look-up in the scene's TOML
//! tree, the list of every key, and a value parsed as the key's own type. The command
//! line's overrides and sweeps set keys through these.

use toml::Value;

/// The value at dotted `key` (array elements by index), if the scene has it.
pub(crate) fn lookup<'a>(doc: &'a mut Value, key: &str) -> Option<&'a mut Value> {
    let mut at = doc;
    for part in key.split('.') {
        at = match at {
            Value::Table(t) => t.get_mut(part)?,
            Value::Array(a) => a.get_mut(part.parse::<usize>().ok()?)?,
            _ => return None,
        };
    }
    (!matches!(at, Value::Table(_) | Value::Array(_))).then_some(at)
}

/// The tags of the scene's serde-tagged enums (`[contact] law`, `[coupling.drag]
/// model`, ...): a table naming another variant than the base's replaces it whole, as
/// the base's variant-only keys would be unknown to the new variant.
const TAGS: [&str; 4] = ["law", "model", "kind", "distribution"];

/// Whether dotted `key` is the tag of a tagged table (`coupling.drag.model`).
pub(crate) fn is_tag(key: &str) -> bool {
    key.rsplit('.')
        .next()
        .is_some_and(|last| TAGS.contains(&last))
}

/// `over` laid over `base`: tables merged key by key (recursively), unless `over` names
/// another variant of a tagged enum ([`TAGS`]); every other value (numbers, strings,
/// arrays such as `[[inlets]]`) replaced whole.
pub(crate) fn merge(base: &mut Value, over: Value) {
    let other_variant = |b: &toml::Table, o: &toml::Table| {
        TAGS.iter()
            .any(|t| o.get(*t).is_some_and(|v| b.get(*t) != Some(v)))
    };
    match (base, over) {
        (Value::Table(b), Value::Table(o)) if !other_variant(b, &o) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (slot, v) => *slot = v,
    }
}

/// Every leaf key of `doc`, dotted, in the order of the tree.
pub(crate) fn leaf_keys(doc: &Value) -> Vec<String> {
    fn walk(v: &Value, prefix: &str, out: &mut Vec<String>) {
        let join = |k: &str| {
            if prefix.is_empty() {
                k.to_string()
            } else {
                format!("{prefix}.{k}")
            }
        };
        match v {
            Value::Table(t) => t.iter().for_each(|(k, v)| walk(v, &join(k), out)),
            Value::Array(a) => a
                .iter()
                .enumerate()
                .for_each(|(i, v)| walk(v, &join(&i.to_string()), out)),
            _ => out.push(prefix.to_string()),
        }
    }
    let mut out = Vec::new();
    walk(doc, "", &mut out);
    out
}

/// `text` parsed as a value of the same type as `like`.
pub(crate) fn parse_like(like: &Value, text: &str) -> Result<Value, String> {
    let t = text.trim();
    match like {
        Value::Float(_) => t
            .parse::<f64>()
            .map(Value::Float)
            .map_err(|_| format!("'{t}' is not a number")),
        Value::Integer(_) => t
            .parse::<i64>()
            .map(Value::Integer)
            .map_err(|_| format!("'{t}' is not a whole number in the range of i64")),
        Value::Boolean(_) => t
            .parse::<bool>()
            .map(Value::Boolean)
            .map_err(|_| format!("'{t}' is not true or false")),
        _ => Ok(Value::String(t.trim_matches('"').to_string())),
    }
}

/// The dotted keys whose values differ between two scenes.
pub(crate) fn differing_keys(a: &crate::Scene, b: &crate::Scene) -> Vec<String> {
    let (va, vb) = (
        Value::try_from(a).expect("a scene serialises"),
        Value::try_from(b).expect("a scene serialises"),
    );
    let (ka, kb) = (leaf_keys(&va), leaf_keys(&vb));
    let mut out: Vec<String> = ka
        .iter()
        .chain(kb.iter().filter(|k| !ka.contains(k)))
        .filter(|k| {
            let get = |v: &Value| {
                let mut v = v.clone();
                lookup(&mut v, k).map(|x| x.clone())
            };
            get(&va) != get(&vb)
        })
        .cloned()
        .collect();
    out.dedup();
    out
}
