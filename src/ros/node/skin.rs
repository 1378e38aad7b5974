//! The skin: tessellated and published at `skin_rate_hz` on a thread of its own, from snapshots
//! of the flesh lengths. A snapshot is dropped while the thread is still busy, so the physics
//! loop never waits for it; the snapshots' buffers go round (two sets, sent back when drawn),
//! so nothing is allocated for them once running.

use crate::ros::msg::{MarkerArray, Time};
use crate::ros::outputs::SkinSource;
use crate::ros::record::{Channel, RecordSender, Sink};
use crate::sim::world::World;
use ros2_client::Publisher;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender, TrySendError};
use std::sync::Arc;

/// Per body: the flesh lengths, and which elements are in use (automatic resolution).
type Lengths = Vec<(Vec<f64>, Vec<bool>)>;

pub(super) struct SkinWorker {
    to_thread: Option<SyncSender<(f64, Lengths)>>,
    back: Receiver<Lengths>,
    spare: Option<Lengths>,
    thread: Option<std::thread::JoinHandle<()>>,
    /// Skin messages handed to the thread.
    pub(super) sent: u64,
}

fn lengths_of(world: &World) -> Lengths {
    world
        .bodies
        .iter()
        .map(|b| (b.now.state.flesh.length.clone(), b.active().to_vec()))
        .collect()
}

impl SkinWorker {
    /// The thread, publishing on `publisher` and (when recorded) writing to `record`.
    pub(super) fn start(
        world: &World,
        publisher: Arc<Publisher<MarkerArray>>,
        mut record: Option<(RecordSender, Channel)>,
    ) -> SkinWorker {
        let (to_thread, from_loop) = sync_channel::<(f64, Lengths)>(1);
        let (back_tx, back) = sync_channel::<Lengths>(2);
        let _ = back_tx.try_send(lengths_of(world));
        let src = SkinSource::new(world);
        let thread = std::thread::spawn(move || {
            crate::ros::record::background_priority();
            let mut mesh = crate::flesh::skin::SkinMesh::default();
            while let Ok((t, lengths)) = from_loop.recv() {
                let l: Vec<&[f64]> = lengths.iter().map(|v| &v.0[..]).collect();
                let act: Vec<&[bool]> = lengths.iter().map(|v| &v.1[..]).collect();
                let m = src.markers(t, &l, &act, Default::default(), &mut mesh);
                drop((l, act));
                let _ = back_tx.try_send(lengths);
                if let Some((r, ch)) = record.as_mut() {
                    let _ = r.write(*ch, Time::from_secs(t).nanos(), &m);
                }
                let _ = publisher.publish(m);
            }
        });
        SkinWorker {
            to_thread: Some(to_thread),
            back,
            spare: Some(lengths_of(world)),
            thread: Some(thread),
            sent: 0,
        }
    }

    /// The world's skin now, to the thread if it is free (else passed over).
    pub(super) fn offer(&mut self, world: &World) {
        if self.spare.is_none() {
            self.spare = self.back.try_recv().ok();
        }
        let (Some(mut set), Some(tx)) = (self.spare.take(), self.to_thread.as_ref()) else {
            return;
        };
        for (dst, b) in set.iter_mut().zip(&world.bodies) {
            dst.0.copy_from_slice(&b.now.state.flesh.length);
            dst.1.copy_from_slice(b.active());
        }
        match tx.try_send((world.t, set)) {
            Err(TrySendError::Full((_, set))) => self.spare = Some(set),
            _ => self.sent += 1,
        }
    }

    /// The thread ends with its channel (after the snapshot it is drawing).
    pub(super) fn finish(&mut self) {
        self.to_thread = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
