//! Reading in a second thread: a streaming reader's records arrive in batches through a
//! bounded channel, so parsing overlaps with the consumer's work (two cores) and memory
//! stays bounded (a few batches in flight). The records, errors included, arrive in file
//! order; after an error nothing more is read.

use std::sync::mpsc::{Receiver, sync_channel};

const BATCH: usize = 1024;

/// The records of `reader`, read ahead in another thread.
pub struct ReadAhead<T> {
    receiver: Receiver<Vec<T>>,
    current: std::vec::IntoIter<T>,
}

impl<T: Send + 'static> ReadAhead<T> {
    /// Starts reading `reader` in a new thread.
    pub fn new<I>(reader: I) -> Self
    where
        I: IntoIterator<Item = T> + Send + 'static,
    {
        let (sender, receiver) = sync_channel::<Vec<T>>(4);
        std::thread::spawn(move || {
            let mut batch = Vec::with_capacity(BATCH);
            for item in reader {
                batch.push(item);
                if batch.len() == BATCH {
                    let full = std::mem::replace(&mut batch, Vec::with_capacity(BATCH));
                    if sender.send(full).is_err() {
                        return; // the consumer stopped
                    }
                }
            }
            if !batch.is_empty() {
                let _ = sender.send(batch);
            }
        });
        Self {
            receiver,
            current: Vec::new().into_iter(),
        }
    }
}

impl<T> Iterator for ReadAhead<T> {
    type Item = T;

    fn next(&mut self) -> Option<T> {
        loop {
            if let Some(item) = self.current.next() {
                return Some(item);
            }
            self.current = self.receiver.recv().ok()?.into_iter();
        }
    }
}
