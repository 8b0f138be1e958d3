//! Sweeps that scale past one machine: a batch tool's items (runs, data sets) are numbered, `--shard K/N`
//! runs every item whose number is K−1 modulo N, and each item's result goes to its own JSON file in
//! `--results DIR`. `merge` reads the files of every shard and gives the report one process would have
//! printed, byte for byte: the same report function runs on the same numbers in the same order, and the
//! floats survive the files exactly (serde_json's `float_roundtrip`).
//!
//! Any batch scheduler can then run a sweep: GNU parallel, Slurm array jobs, Kubernetes indexed jobs. Each
//! job needs only its K, the N, the same arguments and a results directory the merge can read (one
//! shared directory, or one per job, all given to `merge`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use clap::Args;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// Errors of sharding and merging, naming the file or argument.
pub type ShardError = Box<dyn std::error::Error + Send + Sync>;

/// The version of the result files; a merge refuses files of another.
pub const RESULT_FORMAT: u32 = 1;

/// One shard of a sweep: the `index`-th (from 0) of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, from 0.
    pub index: u32,
    /// Shards in the sweep.
    pub count: u32,
}

impl Shard {
    /// The whole sweep in one process.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Whether item number `item` belongs to this shard.
    pub fn takes(&self, item: u64) -> bool {
        item % u64::from(self.count.max(1)) == u64::from(self.index)
    }

    /// Whether this is the whole sweep.
    pub fn is_whole(&self) -> bool {
        self.count == 1
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(formatter, "{}/{}", self.index + 1, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;

    /// `K/N` with 1 ≤ K ≤ N, as schedulers number their jobs from 1 (`$SLURM_ARRAY_TASK_ID`, `{%}`).
    fn from_str(text: &str) -> Result<Shard, String> {
        let expected = || format!("--shard {text:?}: expected K/N with 1 <= K <= N, e.g. 2/4");
        let (k, n) = text.split_once('/').ok_or_else(expected)?;
        let (k, n) = (
            k.trim().parse::<u32>().map_err(|_| expected())?,
            n.trim().parse::<u32>().map_err(|_| expected())?,
        );
        if k == 0 || n == 0 || k > n {
            return Err(expected());
        }
        Ok(Shard {
            index: k - 1,
            count: n,
        })
    }
}

/// The sharding flags of a batch tool.
#[derive(Debug, Clone, Args)]
pub struct ShardArgs {
    /// Run only shard K of N of the items (every N-th, starting at the K-th); needs `--results`.
    #[arg(long, value_name = "K/N", default_value = "1/1")]
    pub shard: Shard,
    /// Write each item's result to its own JSON file in this directory, for `merge`.
    #[arg(long, value_name = "DIR")]
    pub results: Option<PathBuf>,
}

impl Default for ShardArgs {
    fn default() -> Self {
        ShardArgs {
            shard: Shard::WHOLE,
            results: None,
        }
    }
}

impl ShardArgs {
    /// Refuse a partial shard without a results directory: its items would be computed and lost.
    pub fn check(&self) -> Result<(), ShardError> {
        if !self.shard.is_whole() && self.results.is_none() {
            return Err(format!(
                "--shard {} needs --results DIR: a shard's results are only useful merged",
                self.shard
            )
            .into());
        }
        Ok(())
    }
}

/// One item's result file.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ResultFile<S, R> {
    tool: String,
    format: u32,
    /// Everything that decides the results, identical in every shard of one sweep.
    sweep: S,
    /// Items in the whole sweep.
    items: u64,
    item: u64,
    result: R,
}

/// The file of item `item` of `tool` in `directory`.
fn result_path(directory: &Path, tool: &str, item: u64) -> PathBuf {
    directory.join(format!("{tool}-{item:06}.json"))
}

/// Write item `item`'s `result` (of `items` in the sweep described by `sweep`) to `directory`, created if
/// missing. Written to a temporary name and renamed, so a killed job never leaves half a file.
pub fn write_result<S: Serialize, R: Serialize>(
    directory: &Path,
    tool: &str,
    sweep: &S,
    items: u64,
    item: u64,
    result: &R,
) -> Result<(), ShardError> {
    std::fs::create_dir_all(directory).map_err(|error| format!("{}: {error}", directory.display()))?;
    let file = ResultFile {
        tool: tool.to_owned(),
        format: RESULT_FORMAT,
        sweep,
        items,
        item,
        result,
    };
    let path = result_path(directory, tool, item);
    let temporary = path.with_extension("json.partial");
    let text = serde_json::to_string_pretty(&file)?;
    std::fs::write(&temporary, text).map_err(|error| format!("{}: {error}", temporary.display()))?;
    std::fs::rename(&temporary, &path).map_err(|error| format!("{}: {error}", path.display()))?;
    Ok(())
}

/// The tools whose result files are in `directories`, by name.
pub fn tools_in(directories: &[PathBuf]) -> Result<Vec<String>, ShardError> {
    let mut tools = std::collections::BTreeSet::new();
    for directory in directories {
        for path in json_files(directory)? {
            if let Some((tool, _)) = path
                .file_stem()
                .and_then(|stem| stem.to_str())
                .and_then(|stem| stem.rsplit_once('-'))
            {
                tools.insert(tool.to_owned());
            }
        }
    }
    Ok(tools.into_iter().collect())
}

fn json_files(directory: &Path) -> Result<Vec<PathBuf>, ShardError> {
    let entries =
        std::fs::read_dir(directory).map_err(|error| format!("{}: {error}", directory.display()))?;
    let mut files = Vec::new();
    for entry in entries {
        let path = entry
            .map_err(|error| format!("{}: {error}", directory.display()))?
            .path();
        if path.extension().is_some_and(|extension| extension == "json") {
            files.push(path);
        }
    }
    files.sort();
    Ok(files)
}

/// Read every result file of `tool` in `directories`: the sweep they share and the results in item
/// order. Refuses files of another format or another sweep, an item given twice with different results,
/// and a sweep with items missing, naming the files and items.
pub fn read_results<S, R>(directories: &[PathBuf], tool: &str) -> Result<(S, Vec<R>), ShardError>
where
    S: DeserializeOwned + PartialEq,
    R: DeserializeOwned + PartialEq,
{
    let prefix = format!("{tool}-");
    let mut sweep: Option<(S, u64, PathBuf)> = None;
    let mut results: BTreeMap<u64, (R, PathBuf)> = BTreeMap::new();
    for directory in directories {
        for path in json_files(directory)? {
            let is_tool = path
                .file_name()
                .and_then(|name| name.to_str())
                .is_some_and(|name| name.starts_with(&prefix));
            if !is_tool {
                continue;
            }
            let text =
                std::fs::read_to_string(&path).map_err(|error| format!("{}: {error}", path.display()))?;
            let file: ResultFile<S, R> = serde_json::from_str(&text)
                .map_err(|error| format!("{}: not a {tool} result file: {error}", path.display()))?;
            if file.format != RESULT_FORMAT || file.tool != tool {
                return Err(format!(
                    "{}: a {} result file of format {}, expected {tool} format {RESULT_FORMAT}",
                    path.display(),
                    file.tool,
                    file.format
                )
                .into());
            }
            match &sweep {
                None => sweep = Some((file.sweep, file.items, path.clone())),
                Some((first, items, first_path)) => {
                    if *first != file.sweep || *items != file.items {
                        return Err(format!(
                            "{} and {} belong to different sweeps (other arguments); merge one sweep at a \
                             time",
                            first_path.display(),
                            path.display()
                        )
                        .into());
                    }
                }
            }
            if let Some((earlier, earlier_path)) = results.get(&file.item) {
                if *earlier != file.result {
                    return Err(format!(
                        "item {} has two different results: {} and {}",
                        file.item,
                        earlier_path.display(),
                        path.display()
                    )
                    .into());
                }
                continue;
            }
            results.insert(file.item, (file.result, path));
        }
    }
    let Some((sweep, items, _)) = sweep else {
        let listed: Vec<String> = directories.iter().map(|d| d.display().to_string()).collect();
        return Err(format!("no {tool} result files in {}", listed.join(", ")).into());
    };
    let missing: Vec<u64> = (0..items).filter(|item| !results.contains_key(item)).collect();
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(10).map(u64::to_string).collect();
        return Err(format!(
            "{} of {items} {tool} items are missing (items {}{}): a shard has not finished or its results \
             directory was not given",
            missing.len(),
            shown.join(", "),
            if missing.len() > 10 { ", …" } else { "" }
        )
        .into());
    }
    Ok((sweep, results.into_values().map(|(result, _)| result).collect()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_are_parsed_from_one_and_cover_every_item_once() {
        let shards: Vec<Shard> = ["1/4", "2/4", "3/4", "4/4"]
            .iter()
            .map(|text| text.parse().unwrap())
            .collect();
        for item in 0..20u64 {
            assert_eq!(shards.iter().filter(|shard| shard.takes(item)).count(), 1);
        }
        assert_eq!(shards[1].to_string(), "2/4");
        for bad in ["0/4", "5/4", "1/0", "x", "1/", "2-4"] {
            let error = bad.parse::<Shard>().unwrap_err();
            assert!(error.contains(bad), "{error}");
        }
    }

    #[test]
    fn a_partial_shard_needs_a_results_directory() {
        let args = ShardArgs {
            shard: "2/3".parse().unwrap(),
            results: None,
        };
        assert!(args.check().unwrap_err().to_string().contains("--results"));
    }

    #[test]
    fn results_merge_in_item_order_and_gaps_or_other_sweeps_are_refused_by_name() {
        let base = std::env::temp_dir().join(format!("lab-shard-{}", std::process::id()));
        let (a, b) = (base.join("a"), base.join("b"));
        let _ = std::fs::remove_dir_all(&base);
        for item in [0u64, 2] {
            write_result(&a, "demo", &"sweep", 3, item, &(item as f64 * 0.1)).unwrap();
        }
        let missing = read_results::<String, f64>(std::slice::from_ref(&a), "demo")
            .unwrap_err()
            .to_string();
        assert!(
            missing.contains("1 of 3 demo items are missing (items 1)"),
            "{missing}"
        );
        write_result(&b, "demo", &"sweep", 3, 1, &0.1).unwrap();
        let (sweep, results) = read_results::<String, f64>(&[a.clone(), b.clone()], "demo").unwrap();
        assert_eq!(sweep, "sweep");
        assert_eq!(results, [0.0, 0.1, 0.2]);
        write_result(&b, "demo", &"other", 3, 1, &0.1).unwrap();
        let other = read_results::<String, f64>(&[a, b], "demo")
            .unwrap_err()
            .to_string();
        assert!(other.contains("different sweeps"), "{other}");
        let _ = std::fs::remove_dir_all(&base);
    }
}
