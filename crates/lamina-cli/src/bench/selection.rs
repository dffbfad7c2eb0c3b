//! Which runs one scene gets: the techniques, sorts and node allocations that `--techniques`,
//! `--sort` and `--alloc` name.

use super::args::BenchArgs;
use super::report;
use anyhow::{bail, Result};
use lamina::{Alloc, SortMethod, TechniqueKind};

/// The runs of every scene, from the arguments.
pub struct Selection {
    /// The techniques, linked-list first.
    pub techniques: Vec<TechniqueKind>,
    /// The sorts the sorting techniques run with.
    pub sorts: Vec<SortMethod>,
    /// True when the run compares sorts, so the labels name them.
    pub show_sort: bool,
    /// The node allocations other than atomic that add linked-list runs.
    pub allocs: Vec<Alloc>,
}

impl Selection {
    /// Parses `--techniques`, `--sort` and `--alloc`.
    pub fn from_args(args: &BenchArgs) -> Result<Self> {
        let techniques = parse_techniques(&args.techniques)?;
        let sorts = parse_sorts(&args.sort)?;
        let allocs = parse_allocs(&args.alloc)?;
        if !allocs.is_empty() && !techniques.contains(&TechniqueKind::LinkedList) {
            bail!(
                "--alloc {} measures linked-list: add it to --techniques",
                args.alloc
            );
        }
        Ok(Self {
            show_sort: sorts.len() > 1,
            techniques,
            sorts,
            allocs,
        })
    }

    /// Every technique with each sort it runs with, in run order.
    pub fn keys(&self) -> impl Iterator<Item = report::RowKey> + '_ {
        self.techniques
            .iter()
            .flat_map(|&t| sorts_for(t, &self.sorts).into_iter().map(move |s| (t, s)))
    }

    /// How many timed runs one scene gets.
    pub fn runs_per_scene(&self) -> usize {
        self.keys().count() + self.allocs.len()
    }
}

/// Parses `--techniques`: `all` or a comma-separated list, duplicates dropped, linked-list
/// first (it is the reference the others are compared with).
fn parse_techniques(spec: &str) -> Result<Vec<TechniqueKind>> {
    let mut out: Vec<TechniqueKind> = Vec::new();
    if spec.trim() == "all" {
        out.extend_from_slice(TechniqueKind::ALL);
    } else {
        for name in spec.split(',').map(str::trim) {
            if name.is_empty() {
                continue;
            }
            let t = crate::parse_technique(name)
                .map_err(|e| anyhow::anyhow!("--techniques: {e} (or all)"))?;
            if !out.contains(&t) {
                out.push(t);
            }
        }
    }
    if out.is_empty() {
        bail!("--techniques names no technique (give all or a comma-separated list)");
    }
    if let Some(i) = out.iter().position(|&t| t == TechniqueKind::LinkedList) {
        let ll = out.remove(i);
        out.insert(0, ll);
    }
    Ok(out)
}

/// Parses `--sort`: `all` or a comma-separated list of sorts, duplicates dropped.
fn parse_sorts(spec: &str) -> Result<Vec<SortMethod>> {
    if spec.trim() == "all" {
        return Ok(SortMethod::ALL.to_vec());
    }
    let mut out: Vec<SortMethod> = Vec::new();
    for name in spec.split(',').map(str::trim).filter(|n| !n.is_empty()) {
        let sort = crate::parse_sort(name).map_err(|e| anyhow::anyhow!("--sort: {e} (or all)"))?;
        if !out.contains(&sort) {
            out.push(sort);
        }
    }
    if out.is_empty() {
        bail!("--sort names no sort (give insertion, block-merge or all)");
    }
    Ok(out)
}

/// The sorts a technique runs with: every one of `sorts` for the techniques that sort, else
/// one run with none.
fn sorts_for(technique: TechniqueKind, sorts: &[SortMethod]) -> Vec<Option<SortMethod>> {
    if report::resolve_pass(technique).is_some() {
        sorts.iter().copied().map(Some).collect()
    } else {
        vec![None]
    }
}

/// Parses `--alloc`: `all` or a comma-separated list, duplicates dropped; returns the
/// allocations other than atomic (which the linked-list rows always measure).
fn parse_allocs(spec: &str) -> Result<Vec<Alloc>> {
    let named: Vec<Alloc> = if spec.trim() == "all" {
        Alloc::ALL.to_vec()
    } else {
        let mut out = Vec::new();
        for name in spec.split(',').map(str::trim).filter(|n| !n.is_empty()) {
            let alloc = crate::render::parse_alloc(name)
                .map_err(|e| anyhow::anyhow!("--alloc: {e} (or all)"))?;
            if !out.contains(&alloc) {
                out.push(alloc);
            }
        }
        if out.is_empty() {
            bail!("--alloc names no allocation (give atomic, subgroup, paged or all)");
        }
        out
    };
    Ok(named.into_iter().filter(|&a| a != Alloc::Atomic).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn techniques_parse_with_linked_list_first() {
        assert_eq!(
            parse_techniques("all").ok().map(|v| v.len()),
            Some(TechniqueKind::ALL.len())
        );
        let v = parse_techniques("unsorted, linked-list,unsorted").ok();
        assert_eq!(
            v,
            Some(vec![TechniqueKind::LinkedList, TechniqueKind::Unsorted])
        );
        assert!(parse_techniques("magic").is_err());
        assert!(parse_techniques(",").is_err());
    }

    #[test]
    fn sorts_parse() {
        assert_eq!(parse_sorts("all").ok(), Some(SortMethod::ALL.to_vec()));
        assert_eq!(
            parse_sorts("block-merge, insertion,block-merge").ok(),
            Some(vec![SortMethod::BlockMerge, SortMethod::Insertion])
        );
        assert!(parse_sorts("bubble").is_err());
        assert!(parse_sorts(" ,").is_err());
        assert_eq!(
            sorts_for(TechniqueKind::Unsorted, SortMethod::ALL),
            vec![None]
        );
        assert_eq!(
            sorts_for(TechniqueKind::Precalc, SortMethod::ALL).len(),
            SortMethod::ALL.len()
        );
    }

    #[test]
    fn allocs_parse_without_atomic() {
        assert_eq!(parse_allocs("atomic").ok(), Some(vec![]));
        assert_eq!(
            parse_allocs("all").ok(),
            Some(vec![Alloc::Subgroup, Alloc::Paged])
        );
        assert_eq!(
            parse_allocs("paged, atomic,paged").ok(),
            Some(vec![Alloc::Paged])
        );
        assert!(parse_allocs("magic").is_err());
        assert!(parse_allocs(" ,").is_err());
    }
}
