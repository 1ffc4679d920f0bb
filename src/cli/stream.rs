//! What the verbs that run many items (`sweep`, `sim --trials`) share: the JSON Lines output
//! (`--jsonl FILE|-`, a closed pipe not an error), the progress bar on a terminal, the worker
//! pool (`--threads`), `--shard I/N`, and where the summary goes.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};

/// One JSON document per line to a file or stdout.
pub struct JsonLines {
    out: Box<dyn Write + Send>,
    /// The reader closed the pipe: the rest is dropped quietly.
    closed: bool,
}

impl JsonLines {
    /// The writer of `--jsonl PATH` (`-`: stdout), or `None` without the flag.
    pub fn open(path: Option<&PathBuf>) -> Result<Option<JsonLines>> {
        let out: Box<dyn Write + Send> = match path {
            None => return Ok(None),
            Some(p) if p.as_path() == Path::new("-") => {
                Box::new(std::io::BufWriter::new(std::io::stdout()))
            }
            Some(p) => Box::new(std::io::BufWriter::new(
                std::fs::File::create(p)
                    .with_context(|| format!("--jsonl: cannot write {}", p.display()))?,
            )),
        };
        Ok(Some(JsonLines { out, closed: false }))
    }

    /// Writes one line (a library error, so that it can end a run from its sink).
    pub fn line(&mut self, doc: &serde_json::Value) -> climb::Result<()> {
        if self.closed {
            return Ok(());
        }
        match writeln!(self.out, "{doc}") {
            Ok(()) => Ok(()),
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {
                self.closed = true;
                Ok(())
            }
            Err(e) => Err(climb::Error::InvalidInput {
                what: "--jsonl".into(),
                value: format!("cannot write: {e}"),
            }),
        }
    }

    /// Flushes what is buffered.
    pub fn finish(mut self) -> Result<()> {
        match self.out.flush() {
            Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
                bail!("--jsonl: cannot write: {e}")
            }
            _ => Ok(()),
        }
    }
}

/// Whether `--jsonl` is stdout (then the summary goes to stderr).
pub fn to_stdout(path: Option<&PathBuf>) -> bool {
    path.is_some_and(|p| p.as_path() == Path::new("-"))
}

/// A progress bar of `len` items named `unit`, on a terminal and unless `quiet`.
pub fn progress_bar(quiet: bool, len: usize, unit: &str) -> Option<indicatif::ProgressBar> {
    (!quiet && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(len as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(&format!(
                "{{bar:40}} {{pos}}/{{len}} {unit}, {{per_sec}}, {{eta}} left"
            ))
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    })
}

/// The worker pool of `--threads N` (default: every core).
pub fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    if threads == Some(0) {
        bail!("--threads: 0 threads");
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| anyhow!("cannot start the worker threads: {e}"))
}

/// Parses `--shard I/N` (0 ≤ I < N).
pub fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let (i, n) = s
        .split_once('/')
        .ok_or_else(|| anyhow!("--shard: '{s}' is not I/N"))?;
    let i: usize = i
        .trim()
        .parse()
        .map_err(|_| anyhow!("--shard: '{i}' is not a shard index (in '{s}')"))?;
    let n: usize = n
        .trim()
        .parse()
        .map_err(|_| anyhow!("--shard: '{n}' is not a shard count (in '{s}')"))?;
    if n == 0 || i >= n {
        bail!("--shard: {i}/{n} is out of range (give I/N with 0 ≤ I < N)");
    }
    Ok((i, n))
}

/// Prints the summary: on stdout, or on stderr when the lines went to stdout.
pub fn summary(text: &str, lines_on_stdout: bool) -> Result<()> {
    if lines_on_stdout {
        eprint!("{text}");
        Ok(())
    } else {
        super::emit(text)
    }
}
