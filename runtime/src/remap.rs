//! Joint-name mapping: reordering a clip to another skeleton's joint order.
//!
//! Clips of one skeleton can list their joints in different orders (the
//! games105 files do), so clips are matched by joint *name*, never by index.
//! An explicit rename table covers naming differences such as
//! `mixamorig:Hips` versus `Hips`.

use crate::clip::Clip;
use crate::skeleton::Skeleton;
use glam::Vec3;
use std::collections::BTreeMap;
use std::sync::Arc;

/// Why a clip could not be mapped onto a skeleton.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}", describe(.missing, .extra, .parents))]
pub struct RemapError {
    /// Joints of the target skeleton that the clip lacks.
    pub missing: Vec<String>,
    /// Joints of the clip that the target skeleton lacks.
    pub extra: Vec<String>,
    /// Joints whose parent differs between the two, as `joint: clip parent → target parent`.
    pub parents: Vec<String>,
}

fn describe(missing: &[String], extra: &[String], parents: &[String]) -> String {
    let mut parts = Vec::new();
    if !missing.is_empty() {
        parts.push(format!("missing joints: {}", missing.join(", ")));
    }
    if !extra.is_empty() {
        parts.push(format!("extra joints: {}", extra.join(", ")));
    }
    if !parents.is_empty() {
        parts.push(format!("different parents: {}", parents.join(", ")));
    }
    format!("skeletons do not match: {}", parts.join("; "))
}

/// A rename table from the clip's joint names to the target's.
pub type Renames = BTreeMap<String, String>;

/// Reorders `clip` to `target`'s joint order by name, after applying
/// `renames` to the clip's names. The result animates `target` itself.
/// Fails with every missing, extra and re-parented joint listed.
pub fn remap(clip: &Clip, target: &Arc<Skeleton>, renames: &Renames) -> Result<Clip, RemapError> {
    let source = clip.skeleton();
    let renamed: Vec<&str> = source
        .names
        .iter()
        .map(|n| renames.get(n).map_or(n.as_str(), String::as_str))
        .collect();
    let index_of = |name: &str| renamed.iter().position(|n| *n == name);
    let mapping: Vec<Option<usize>> = target.names.iter().map(|n| index_of(n)).collect();
    let missing: Vec<String> = target
        .names
        .iter()
        .zip(&mapping)
        .filter(|(_, m)| m.is_none())
        .map(|(n, _)| n.clone())
        .collect();
    let extra: Vec<String> = renamed
        .iter()
        .filter(|n| target.find(n).is_none())
        .map(|n| (*n).to_owned())
        .collect();
    let parents = parent_differences(source, &renamed, target, &mapping);
    if !missing.is_empty() || !extra.is_empty() || !parents.is_empty() {
        return Err(RemapError {
            missing,
            extra,
            parents,
        });
    }
    let mapping: Vec<usize> = mapping.into_iter().flatten().collect();
    Ok(reorder(clip, target, &mapping))
}

fn parent_differences(
    source: &Skeleton,
    renamed: &[&str],
    target: &Skeleton,
    mapping: &[Option<usize>],
) -> Vec<String> {
    let name =
        |p: Option<usize>, names: &dyn Fn(usize) -> String| p.map_or("(root)".to_owned(), names);
    target
        .names
        .iter()
        .zip(mapping)
        .enumerate()
        .filter_map(|(t, (joint, m))| {
            let s = (*m)?;
            let source_parent = name(source.parents[s], &|p| renamed[p].to_owned());
            let target_parent = name(target.parents[t], &|p| target.names[p].clone());
            (source_parent != target_parent)
                .then(|| format!("{joint}: {source_parent} → {target_parent}"))
        })
        .collect()
}

/// Builds the clip with target joint `t` taken from source joint `mapping[t]`.
fn reorder(clip: &Clip, target: &Arc<Skeleton>, mapping: &[usize]) -> Clip {
    let frames = clip.frame_count();
    let mut rotations = Vec::with_capacity(frames * mapping.len());
    let mut translations = clip
        .translations(0)
        .map(|_| Vec::with_capacity(frames * mapping.len()));
    for f in 0..frames {
        let r = clip.rotations(f);
        rotations.extend(mapping.iter().map(|&s| r[s]));
        if let (Some(out), Some(t)) = (&mut translations, clip.translations(f)) {
            out.extend(
                mapping
                    .iter()
                    .enumerate()
                    .map(|(k, &s)| if k == 0 { Vec3::ZERO } else { t[s] }),
            );
        }
    }
    Clip::new(
        Arc::clone(target),
        clip.frame_time(),
        clip.root_positions().to_vec(),
        rotations,
        translations,
    )
    .expect("remapping keeps every array's shape")
}
