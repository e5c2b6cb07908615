//! DDS transport to the robot over RustDDS (pure-Rust RTPS, interoperates with Eclipse Cyclone
//! DDS, which unitree_sdk2 uses): publishes `rt/lowcmd` and subscribes `rt/lowstate` with
//! Unitree's type names, on one domain (0 for the robot), advertised only on the interface
//! `--iface` names.
//!
//! QoS as unitree_sdk2's channels get them (it creates its writers and readers with Cyclone's
//! defaults): the LowCmd writer reliable (100 ms max blocking) and the LowState reader best
//! effort; both volatile, keep last 1 (the reader keeps 16, see [`READER_DEPTH`]). A reliable writer and a best-effort reader match, so
//! the robot's Cyclone endpoints (also reliable writer / best-effort reader) match ours.
//!
//! Incoming LowState is handed on as the raw serialized payload: decoding, the size and CRC
//! checks and the logging of rejections are the runtime's ([`crate::safety::accept_state`]).

use std::marker::PhantomData;
use std::net::IpAddr;

use rustdds::bytes::Bytes;
use rustdds::no_key::{
    DataReader, DataWriter, Decode, DefaultDecoder, DeserializerAdapter, SerializerAdapter,
};
use rustdds::policy::{Durability, History, Reliability};
use rustdds::{
    DomainParticipant, DomainParticipantBuilder, QosPolicies, QosPolicyBuilder,
    RepresentationIdentifier, TopicKind,
};

use crate::codec::to_cdr_body;
use crate::msg::{LOW_CMD_TOPIC, LOW_CMD_TYPE, LOW_STATE_TOPIC, LOW_STATE_TYPE, LowCmd};

/// A serialized payload as received (encapsulation header + body).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RawPayload(pub Vec<u8>);

/// Errors of the transport, each naming what failed.
#[derive(Debug, thiserror::Error)]
pub enum TransportError {
    #[error("network interface '{name}' not found or without an IPv4 address (have: {known})")]
    NoInterface { name: String, known: String },
    #[error("DDS {what}: {detail}")]
    Dds { what: &'static str, detail: String },
}

fn dds<E: std::fmt::Debug>(what: &'static str) -> impl FnOnce(E) -> TransportError {
    move |e| TransportError::Dds {
        what,
        detail: format!("{e:?}"),
    }
}

/// The IPv4 addresses of the interface called `name` (e.g. "lo", "eth0", "enp3s0").
pub fn interface_addresses(name: &str) -> Result<Vec<IpAddr>, TransportError> {
    let all = netdev::get_interfaces();
    let addrs: Vec<IpAddr> = all
        .iter()
        .filter(|i| i.name == name)
        .flat_map(|i| i.ipv4.iter().map(|n| IpAddr::V4(n.addr())))
        .collect();
    if addrs.is_empty() {
        let known: Vec<String> = all
            .iter()
            .map(|i| {
                let v4: Vec<String> = i.ipv4.iter().map(|n| n.addr().to_string()).collect();
                format!("{} [{}]", i.name, v4.join(", "))
            })
            .collect();
        return Err(TransportError::NoInterface {
            name: name.to_string(),
            known: known.join("; "),
        });
    }
    Ok(addrs)
}

/// Writes a LowCmd as its XCDR1 body; RustDDS adds the `CDR_LE` header.
pub struct LowCmdAdapter;

impl SerializerAdapter<LowCmd> for LowCmdAdapter {
    type Error = std::convert::Infallible;
    fn output_encoding() -> RepresentationIdentifier {
        RepresentationIdentifier::CDR_LE
    }
    fn to_bytes(value: &LowCmd) -> Result<Bytes, Self::Error> {
        Ok(Bytes::from(to_cdr_body(value)))
    }
}

/// Reads any XCDR1 payload back into header + body, leaving the checks to the runtime.
pub struct RawAdapter;

/// The decoder of [`RawAdapter`].
#[derive(Clone, Copy)]
pub struct RawDecoder(PhantomData<()>);

const ENCODINGS: [RepresentationIdentifier; 2] = [
    RepresentationIdentifier::CDR_LE,
    RepresentationIdentifier::CDR_BE,
];

impl DeserializerAdapter<RawPayload> for RawAdapter {
    type Error = std::convert::Infallible;
    type Decoded = RawPayload;
    fn supported_encodings() -> &'static [RepresentationIdentifier] {
        &ENCODINGS
    }
    fn transform_decoded(decoded: RawPayload) -> RawPayload {
        decoded
    }
}

impl<'de> Decode<'de, RawPayload> for RawDecoder {
    type Error = std::convert::Infallible;
    fn decode_bytes(
        self,
        input: &'de [u8],
        encoding: RepresentationIdentifier,
    ) -> Result<RawPayload, Self::Error> {
        let id = if encoding == RepresentationIdentifier::CDR_BE {
            crate::cdr::CDR_BE
        } else {
            crate::cdr::CDR_LE
        };
        let mut payload = Vec::with_capacity(input.len() + 4);
        payload.extend_from_slice(&[id[0], id[1], 0, 0]);
        payload.extend_from_slice(input);
        Ok(RawPayload(payload))
    }
}

impl DefaultDecoder<RawPayload> for RawAdapter {
    type Decoder = RawDecoder;
    const DECODER: RawDecoder = RawDecoder(PhantomData);
}

fn writer_qos() -> QosPolicies {
    QosPolicyBuilder::new()
        .reliability(Reliability::Reliable {
            max_blocking_time: rustdds::Duration::from_millis(100),
        })
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 1 })
        .build()
}

/// Reader history: local to the reader (it plays no part in matching). Deeper than Cyclone's
/// default of 1 so that every state that arrives between two command ticks is seen and
/// checked, not only the newest.
const READER_DEPTH: i32 = 16;

fn reader_qos() -> QosPolicies {
    QosPolicyBuilder::new()
        .reliability(Reliability::BestEffort)
        .durability(Durability::Volatile)
        .history(History::KeepLast {
            depth: READER_DEPTH,
        })
        .build()
}

/// The robot link: one participant, the LowCmd writer and the LowState reader.
pub struct Transport {
    // Field order = drop order: endpoints before their participant.
    writer: DataWriter<LowCmd, LowCmdAdapter>,
    reader: DataReader<RawPayload, RawAdapter>,
    _participant: DomainParticipant,
}

impl Transport {
    /// Joins `domain` on the interface `iface` and creates both endpoints.
    pub fn open(iface: &str, domain: u16) -> Result<Self, TransportError> {
        Self::open_topics(iface, domain, LOW_CMD_TOPIC, LOW_STATE_TOPIC)
    }

    /// As [`open`](Self::open) with other topic names (tests, sim bridges).
    pub fn open_topics(
        iface: &str,
        domain: u16,
        cmd_topic: &str,
        state_topic: &str,
    ) -> Result<Self, TransportError> {
        let addrs = interface_addresses(iface)?;
        let participant = DomainParticipantBuilder::new(domain)
            .with_only_networks(addrs)
            .build()
            .map_err(dds("participant"))?;
        let cmd = participant
            .create_topic(
                cmd_topic.to_string(),
                LOW_CMD_TYPE.to_string(),
                &writer_qos(),
                TopicKind::NoKey,
            )
            .map_err(dds("topic rt/lowcmd"))?;
        let state = participant
            .create_topic(
                state_topic.to_string(),
                LOW_STATE_TYPE.to_string(),
                &reader_qos(),
                TopicKind::NoKey,
            )
            .map_err(dds("topic rt/lowstate"))?;
        let publisher = participant
            .create_publisher(&writer_qos())
            .map_err(dds("publisher"))?;
        let subscriber = participant
            .create_subscriber(&reader_qos())
            .map_err(dds("subscriber"))?;
        let writer = publisher
            .create_datawriter_no_key::<LowCmd, LowCmdAdapter>(&cmd, Some(writer_qos()))
            .map_err(dds("LowCmd writer"))?;
        let reader = subscriber
            .create_datareader_no_key::<RawPayload, RawAdapter>(&state, Some(reader_qos()))
            .map_err(dds("LowState reader"))?;
        Ok(Transport {
            writer,
            reader,
            _participant: participant,
        })
    }

    /// Publishes one command.
    pub fn publish(&self, cmd: &LowCmd) -> Result<(), TransportError> {
        self.writer
            .write(cmd.clone(), None)
            .map_err(dds("write LowCmd"))
    }

    /// Takes every LowState payload received since the last call, oldest first.
    pub fn take_states(&mut self) -> Result<Vec<RawPayload>, TransportError> {
        let mut out = Vec::new();
        while let Some(sample) = self
            .reader
            .take_next_sample()
            .map_err(dds("take LowState"))?
        {
            out.push(sample.into_value());
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loopback_resolves_and_unknown_interfaces_are_named() {
        let lo = interface_addresses("lo").unwrap();
        assert!(lo.contains(&IpAddr::from([127, 0, 0, 1])), "{lo:?}");
        let err = interface_addresses("nope0").unwrap_err().to_string();
        assert!(
            err.contains("'nope0' not found") && err.contains("lo ["),
            "{err}"
        );
    }

    #[test]
    fn raw_decoder_restores_the_header() {
        let p = RawDecoder(PhantomData)
            .decode_bytes(&[9, 8], RepresentationIdentifier::CDR_BE)
            .unwrap();
        assert_eq!(p.0, vec![0, 0, 0, 0, 9, 8]);
    }
}
