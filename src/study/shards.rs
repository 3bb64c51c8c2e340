//! Studies larger than one machine: a map's cells split into deterministic shards, each computed
//! on its own (another process, another machine), and the shards merged back into the whole
//! map, refusing sets that do not make one.

use super::map::{MAX_REASONS, MapResult, Shard};

/// Why shards cannot be merged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MergeError {
    #[error("nothing to merge")]
    Empty,
    #[error(
        "{0} and {1} are shards of different maps (axes, objective, band, solver or parameters differ)"
    )]
    Mismatched(String, String),
    #[error("{0} and {1} disagree on the number of shards ({2} and {3})")]
    ShardCount(String, String, usize, usize),
    #[error("{0} and {1} are both shard {2}/{3}")]
    Duplicate(String, String, usize, usize),
    #[error("shard {0} of {1} is missing (have {2})")]
    Missing(String, usize, String),
    #[error(
        "{0} is unfinished (the last checkpoint of a shard that was stopped): run its shard again \
         with --resume"
    )]
    Incomplete(String),
}

/// Joins the shards of one map (each named, for the messages) into the whole map. Refuses
/// shards of different maps, a shard given twice, a missing shard and an incomplete one.
pub fn merge(parts: &[(String, MapResult)]) -> Result<MapResult, MergeError> {
    let Some((name0, first)) = parts.first() else {
        return Err(MergeError::Empty);
    };
    let n = first.shard.n;
    let mut by_k: Vec<Option<&str>> = vec![None; n];
    for (name, part) in parts {
        if part.spec != first.spec || part.cells.len() != first.cells.len() {
            return Err(MergeError::Mismatched(name0.clone(), name.clone()));
        }
        if part.shard.n != n {
            return Err(MergeError::ShardCount(
                name0.clone(),
                name.clone(),
                n,
                part.shard.n,
            ));
        }
        let slot = &mut by_k[part.shard.k - 1];
        if let Some(other) = slot {
            return Err(MergeError::Duplicate(
                other.to_string(),
                name.clone(),
                part.shard.k,
                n,
            ));
        }
        *slot = Some(name);
        if !part.is_complete() {
            return Err(MergeError::Incomplete(name.clone()));
        }
    }
    let missing: Vec<String> = (1..=n)
        .filter(|k| by_k[k - 1].is_none())
        .map(|k| k.to_string())
        .collect();
    if !missing.is_empty() {
        let have: Vec<String> = parts.iter().map(|(_, p)| p.shard.k.to_string()).collect();
        return Err(MergeError::Missing(missing.join(", "), n, have.join(", ")));
    }
    let mut out = MapResult::empty(first.spec, Shard::WHOLE);
    for (_, part) in parts {
        for (k, c) in part.cells.iter().enumerate() {
            if c.is_some() {
                out.cells[k] = *c;
            }
        }
        out.reasons.extend(part.reasons.iter().cloned());
    }
    // each shard kept its own first reasons: together they hold the whole map's first ones
    out.reasons.sort_by_key(|(k, _)| *k);
    out.reasons.truncate(MAX_REASONS);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::control::Control;
    use crate::study::map::compute;
    use crate::study::map::tests::spec;

    #[test]
    fn shards_split_every_cell_once_and_merge_checks_the_set() {
        let s = spec(5, 3);
        let control = Control::default();
        let whole = compute(&s, Shard::WHOLE, &control, &mut |_| {}).0;
        let parts: Vec<(String, MapResult)> = (1..=4)
            .map(|k| {
                let shard = Shard::new(k, 4).unwrap();
                let r = compute(&s, shard, &Control::default(), &mut |_| {}).0;
                assert!(r.is_complete());
                (format!("part{k}"), r)
            })
            .collect();
        let mut count = vec![0; s.cells()];
        for (_, p) in &parts {
            for (k, c) in p.cells.iter().enumerate() {
                count[k] += usize::from(c.is_some());
            }
        }
        assert!(count.iter().all(|&c| c == 1));
        assert_eq!(merge(&parts).unwrap(), whole);
        let missing = merge(&parts[..3]).unwrap_err();
        assert!(matches!(missing, MergeError::Missing(ref m, 4, _) if m == "4"));
        let mut dup = parts.clone();
        dup[3] = ("again".into(), parts[2].1.clone());
        assert!(matches!(
            merge(&dup).unwrap_err(),
            MergeError::Duplicate(_, _, 3, 4)
        ));
        let mut other = parts.clone();
        other[1].1.spec.x.max = 2e6;
        assert!(matches!(
            merge(&other).unwrap_err(),
            MergeError::Mismatched(..)
        ));
        let mut cut = parts.clone();
        cut[0].1.cells[0] = None;
        assert!(matches!(
            merge(&cut).unwrap_err(),
            MergeError::Incomplete(_)
        ));
    }
}
