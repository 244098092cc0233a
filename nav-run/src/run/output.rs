//! The files a run writes, all atomically: nothing appears under a final name unless the
//! whole run succeeded.
//!
//! The writing (float formatting and file output, about half of a drive_0708 run's work)
//! happens in a second thread: [`RunOutput`] hands the epochs and aiding outcomes over in
//! batches, in order, to [`RunWriters`] running there, so the engine's thread only
//! integrates. Memory stays bounded (a few batches in flight).

use nav_engine::engine::{AidOutcome, EngineError, Sink, Solution};
use nav_engine::evaluate::EvaluationTap;
use nav_engine::io::IoError;
use nav_engine::io::kfgins_nav::{NavRecord, NavResultWriter};
use nav_engine::io::solution_csv::{FloatCsvWriter, SolutionCsvWriter};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{SyncSender, sync_channel};
use std::thread::JoinHandle;

/// The writers of one run (each optional), written synchronously.
pub struct RunWriters {
    week: u32,
    navresult: Option<NavResultWriter>,
    solution: Option<FloatCsvWriter>,
    innovations: Option<SolutionCsvWriter>,
    tap: Option<EvaluationTap>,
}

impl RunWriters {
    /// Opens the writers of the files named.
    pub fn create(
        week: u32,
        navresult: Option<&Path>,
        solution: Option<&Path>,
        innovations: Option<&Path>,
    ) -> Result<Self, IoError> {
        Ok(Self {
            week,
            navresult: navresult.map(NavResultWriter::create).transpose()?,
            solution: solution.map(FloatCsvWriter::create).transpose()?,
            innovations: innovations.map(SolutionCsvWriter::create).transpose()?,
            tap: None,
        })
    }

    /// Keeps the solution epochs an evaluation at `reference_times` needs (builder).
    pub fn with_evaluation_tap(mut self, reference_times: Vec<f64>) -> Self {
        self.tap = Some(EvaluationTap::new(reference_times));
        self
    }

    /// Takes the evaluation tap out (before [`finish`](Self::finish)).
    pub fn take_tap(&mut self) -> Option<EvaluationTap> {
        self.tap.take()
    }

    /// Moves every file to its final name; returns the names and the evaluation tap.
    pub fn finish_with_tap(mut self) -> Result<(Vec<PathBuf>, Option<EvaluationTap>), IoError> {
        let tap = self.take_tap();
        Ok((self.finish()?, tap))
    }

    /// Moves every file to its final name; returns the names.
    pub fn finish(self) -> Result<Vec<PathBuf>, IoError> {
        let mut out = Vec::new();
        if let Some(w) = self.navresult {
            out.push(w.finish()?);
        }
        if let Some(w) = self.solution {
            out.push(w.finish()?);
        }
        if let Some(w) = self.innovations {
            out.push(w.finish()?);
        }
        Ok(out)
    }
}

impl Sink for RunWriters {
    fn epoch(&mut self, s: &Solution) -> Result<(), EngineError> {
        if self.navresult.is_some() || self.tap.is_some() {
            let record = NavRecord {
                week: self.week,
                time: s.time,
                latitude_deg: s.latitude_deg,
                longitude_deg: s.longitude_deg,
                height: s.height,
                velocity_north: s.velocity_north,
                velocity_east: s.velocity_east,
                velocity_down: s.velocity_down,
                roll_deg: s.roll_deg,
                pitch_deg: s.pitch_deg,
                yaw_deg: s.yaw_deg,
            };
            if let Some(w) = &mut self.navresult {
                w.write(&record)?;
            }
            if let Some(t) = &mut self.tap {
                let sigma = nalgebra::Vector3::new(s.sd_north, s.sd_east, s.sd_down);
                t.record(&record, Some(sigma));
            }
        }
        if let Some(w) = &mut self.solution {
            w.write(s)?;
        }
        Ok(())
    }

    fn aid(&mut self, o: &AidOutcome) -> Result<(), EngineError> {
        if let Some(w) = &mut self.innovations {
            w.write(o)?;
        }
        Ok(())
    }
}

/// One thing to write, in run order.
enum Item {
    Epoch(Box<Solution>),
    Aid(AidOutcome),
}

const BATCH: usize = 1024;

/// The writers of one run in a second thread (see the module documentation).
pub struct RunOutput {
    batch: Vec<Item>,
    sender: Option<SyncSender<Vec<Item>>>,
    worker: Option<JoinHandle<Result<RunWriters, EngineError>>>,
}

impl Drop for RunOutput {
    /// Waits for the output thread, so that a run that stops early has removed its
    /// temporary files before the next run (of the same outputs) starts.
    fn drop(&mut self) {
        self.sender = None;
        if let Some(worker) = self.worker.take() {
            let _ = worker.join();
        }
    }
}

fn thread_failed() -> EngineError {
    EngineError::Input(IoError::Write {
        path: PathBuf::from("<output thread>"),
        source: std::io::Error::other("the output thread stopped unexpectedly"),
    })
}

impl RunOutput {
    /// Opens the writers of the files named (see [`RunWriters::create`]) and starts the
    /// output thread.
    pub fn create(
        week: u32,
        navresult: Option<&Path>,
        solution: Option<&Path>,
        innovations: Option<&Path>,
    ) -> Result<Self, IoError> {
        Ok(Self::start(RunWriters::create(
            week,
            navresult,
            solution,
            innovations,
        )?))
    }

    /// Keeps the solution epochs an evaluation at `reference_times` needs (builder; before
    /// the first epoch).
    pub fn with_evaluation_tap(self, reference_times: Vec<f64>) -> Self {
        match self.into_writers() {
            Ok(w) => Self::start(w.with_evaluation_tap(reference_times)),
            Err(_) => Self {
                batch: Vec::new(),
                sender: None,
                worker: None,
            },
        }
    }

    fn start(mut writers: RunWriters) -> Self {
        let (sender, receiver) = sync_channel::<Vec<Item>>(4);
        let worker = std::thread::spawn(move || {
            for batch in receiver {
                for item in batch {
                    match item {
                        Item::Epoch(s) => writers.epoch(&s)?,
                        Item::Aid(o) => writers.aid(&o)?,
                    }
                }
            }
            Ok(writers)
        });
        Self {
            batch: Vec::with_capacity(BATCH),
            sender: Some(sender),
            worker: Some(worker),
        }
    }

    fn push(&mut self, item: Item) -> Result<(), EngineError> {
        self.batch.push(item);
        if self.batch.len() >= BATCH {
            let batch = std::mem::replace(&mut self.batch, Vec::with_capacity(BATCH));
            let sent = self.sender.as_ref().is_some_and(|s| s.send(batch).is_ok());
            if !sent {
                // the thread stopped on an error: report it
                return Err(self.join().err().unwrap_or_else(thread_failed));
            }
        }
        Ok(())
    }

    fn join(&mut self) -> Result<RunWriters, EngineError> {
        self.sender = None;
        match self.worker.take().map(|w| w.join()) {
            Some(Ok(result)) => result,
            _ => Err(thread_failed()),
        }
    }

    /// Waits for the output thread and returns its writers, every file still under its
    /// temporary name ([`RunWriters::finish`] commits them; dropping them removes them).
    pub fn writers(self) -> Result<RunWriters, EngineError> {
        self.into_writers()
    }

    fn into_writers(mut self) -> Result<RunWriters, EngineError> {
        let batch = std::mem::take(&mut self.batch);
        if !batch.is_empty() {
            let sent = self.sender.as_ref().is_some_and(|s| s.send(batch).is_ok());
            if !sent {
                return Err(self.join().err().unwrap_or_else(thread_failed));
            }
        }
        self.join()
    }

    /// Waits for the output thread, moves every file to its final name; returns the names
    /// and the evaluation tap, if one was set.
    pub fn finish(self) -> Result<(Vec<PathBuf>, Option<EvaluationTap>), EngineError> {
        Ok(self.into_writers()?.finish_with_tap()?)
    }
}

impl Sink for RunOutput {
    fn epoch(&mut self, s: &Solution) -> Result<(), EngineError> {
        self.push(Item::Epoch(Box::new(*s)))
    }

    fn aid(&mut self, o: &AidOutcome) -> Result<(), EngineError> {
        self.push(Item::Aid(*o))
    }
}
