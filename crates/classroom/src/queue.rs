//! The reading queue: photos are read a few at a time on blocking threads, and only so many
//! wait. A photo past the queue's length is refused at once (the page says "many photos at
//! once" and sends it again after `Retry-After`), so that thirty phones at once cannot make
//! the server hold thirty decoded photos or answer after minutes.

use std::sync::Arc;

use hpl_core::LayoutMode;
use hpl_reader::{ReadError, Reader, Reading};
use tokio::sync::Semaphore;

/// The queue is full: come back later.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("too many photos are being read; send this one again in a moment")]
pub struct QueueFull;

/// Photos being read and waiting.
#[derive(Debug)]
pub struct ReadingQueue {
    places: Arc<Semaphore>,
    workers: Arc<Semaphore>,
}

impl ReadingQueue {
    /// Reads `workers` photos at once, with at most `length` accepted (being read or waiting).
    pub fn new(workers: usize, length: usize) -> ReadingQueue {
        ReadingQueue {
            places: Arc::new(Semaphore::new(length.max(1))),
            workers: Arc::new(Semaphore::new(workers.max(1))),
        }
    }

    /// A place in the queue, or [`QueueFull`].
    pub fn enter(&self) -> Result<Place, QueueFull> {
        Arc::clone(&self.places)
            .try_acquire_owned()
            .map(|permit| Place {
                _permit: permit,
                workers: Arc::clone(&self.workers),
            })
            .map_err(|_| QueueFull)
    }
}

/// A photo's place in the queue, held while it waits and while it is read.
#[derive(Debug)]
pub struct Place {
    _permit: tokio::sync::OwnedSemaphorePermit,
    workers: Arc<Semaphore>,
}

impl Place {
    /// Reads `bytes` with `reader` when a worker is free (the one reading path,
    /// [`Reader::read_bytes`]).
    pub async fn read(
        self,
        reader: Arc<Reader>,
        bytes: Arc<Vec<u8>>,
        mode: Option<LayoutMode>,
    ) -> Result<Reading, ReadError> {
        let _worker = self
            .workers
            .acquire_owned()
            .await
            .expect("the workers' semaphore is never closed");
        match tokio::task::spawn_blocking(move || reader.read_bytes(&bytes, mode)).await {
            Ok(reading) => reading,
            // A panic inside the reader is a bug; the request gets an error, not a crash.
            Err(e) => Err(ReadError::Model {
                path: "<reader>".to_owned(),
                reason: format!("reading the photo failed unexpectedly ({e})"),
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn a_full_queue_refuses_and_frees_its_places() {
        let queue = ReadingQueue::new(1, 2);
        let a = queue.enter().unwrap();
        let _b = queue.enter().unwrap();
        assert_eq!(queue.enter().unwrap_err(), QueueFull);
        drop(a);
        assert!(queue.enter().is_ok());
    }
}
