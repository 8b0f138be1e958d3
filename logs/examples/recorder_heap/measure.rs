//! Live heap, RSS, and the model of the MCAP writer's chunk indexes it is compared with.

use std::collections::BTreeMap;
use std::error::Error;
use std::path::Path;

use mcap::records::ChunkIndex;
use stats_alloc::INSTRUMENTED_SYSTEM;

pub(crate) fn live_bytes() -> i64 {
    // `stats_alloc` adds a realloc's growth to `bytes_allocated` and its shrinking to `bytes_deallocated`
    // already; its `bytes_reallocated` repeats the same difference.
    let stats = INSTRUMENTED_SYSTEM.stats();
    stats.bytes_allocated as i64 - stats.bytes_deallocated as i64
}

fn rss_kib() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|line| line.strip_prefix("VmRSS:"))
        .and_then(|rest| rest.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap_or(0)
}

/// Live bytes of a `Vec<ChunkIndex>` grown one push per chunk, as `mcap::Writer::finish_chunk` grows its
/// own, each with `channels[i]` message-index offsets and the "zstd" compression name.
fn model_bytes(channels: &[u8]) -> i64 {
    let before = live_bytes();
    let mut indexes: Vec<ChunkIndex> = Vec::new();
    for (chunk, count) in channels.iter().enumerate() {
        let message_index_offsets: BTreeMap<u16, u64> =
            (1..=u16::from(*count)).map(|id| (id, chunk as u64)).collect();
        indexes.push(ChunkIndex {
            message_start_time: 0,
            message_end_time: 0,
            chunk_start_offset: 0,
            chunk_length: 0,
            message_index_offsets,
            message_index_length: 0,
            compression: String::from("zstd"),
            compressed_size: 0,
            uncompressed_size: 0,
        });
    }
    let held = live_bytes() - before;
    drop(std::hint::black_box(indexes));
    held
}

/// One row of the table, and the running baseline it is measured against.
pub(crate) struct Table {
    /// Whether to build the model each sample: it allocates as much again and frees it, which leaves the
    /// main thread's malloc arena as big, so RSS is only the recorder's without it.
    model: bool,
    baseline: Option<(usize, i64, i64)>,
    rows: Vec<(usize, i64)>,
}

impl Table {
    pub(crate) fn new(capacity: usize, model: bool) -> Self {
        println!("chunks  live_heap_B  growth_B  growth_per_chunk_B  model_growth_B  rss_KiB");
        Table {
            model,
            baseline: None,
            rows: Vec::with_capacity(capacity),
        }
    }

    pub(crate) fn sample(&mut self, chunks: usize, channels: &[u8]) {
        let live = live_bytes();
        let model = if self.model {
            model_bytes(&channels[..chunks])
        } else {
            0
        };
        let Some((base_chunks, base_live, base_model)) = self.baseline else {
            self.baseline = Some((chunks, live, model));
            println!(
                "{chunks:>6}  {live:>11}  (baseline after warm-up)  {:>34}",
                rss_kib()
            );
            return;
        };
        let growth = live - base_live;
        let per_chunk = growth as f64 / (chunks - base_chunks) as f64;
        let model_growth = model - base_model;
        println!(
            "{chunks:>6}  {live:>11}  {growth:>8}  {per_chunk:>18.1}  {model_growth:>14}  {:>7}",
            rss_kib()
        );
        self.rows.push((chunks, growth));
    }

    /// Least-squares bytes per chunk over the samples after the baseline.
    pub(crate) fn slope(&self) -> f64 {
        let count = self.rows.len() as f64;
        let mean_x = self.rows.iter().map(|row| row.0 as f64).sum::<f64>() / count;
        let mean_y = self.rows.iter().map(|row| row.1 as f64).sum::<f64>() / count;
        let (mut numerator, mut denominator) = (0.0, 0.0);
        for (x, y) in &self.rows {
            numerator += (*x as f64 - mean_x) * (*y as f64 - mean_y);
            denominator += (*x as f64 - mean_x).powi(2);
        }
        numerator / denominator
    }

    pub(crate) fn baseline_live(&self) -> i64 {
        self.baseline.map_or(0, |baseline| baseline.1)
    }
}

/// Model what the writer of a finished file held for its summary when it finished.
pub(crate) fn inspect(path: &Path) -> Result<(), Box<dyn Error>> {
    let bytes = std::fs::read(path)?;
    let summary = mcap::Summary::read(&bytes)?.ok_or_else(|| format!("{} has no summary", path.display()))?;
    drop(bytes);
    let mut histogram: BTreeMap<usize, usize> = BTreeMap::new();
    for index in &summary.chunk_indexes {
        *histogram.entry(index.message_index_offsets.len()).or_default() += 1;
    }
    let channels: Vec<u8> = summary
        .chunk_indexes
        .iter()
        .map(|index| u8::try_from(index.message_index_offsets.len()).unwrap_or(u8::MAX))
        .collect();
    let model = model_bytes(&channels);
    let chunks = channels.len().max(1);
    println!("{}: {} chunks", path.display(), channels.len());
    for (count, chunks_with) in &histogram {
        println!("  {chunks_with:>6} chunks with {count} channels");
    }
    println!(
        "the writer's chunk indexes (model): {model} B, {:.1} B per chunk ({} B inline per ChunkIndex)",
        model as f64 / chunks as f64,
        std::mem::size_of::<ChunkIndex>()
    );
    Ok(())
}
