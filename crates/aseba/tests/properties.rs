//! Property tests: the decoders never panic, encoding round-trips, and chunking does not matter.

use hpl_aseba::frame::{self, MAX_PAYLOAD_LEN};
use hpl_aseba::{
    DescriptionHeader, Error, ExecutionFlags, Frame, FrameDecoder, Message, NativeFunction,
    NativeParameter, kind,
};
use proptest::prelude::*;

/// Every type this crate decodes into a dedicated variant.
const MODELLED: [u16; 24] = [
    kind::LIST_NODES,
    kind::NODE_PRESENT,
    kind::GET_DESCRIPTION,
    kind::GET_NODE_DESCRIPTION,
    kind::DESCRIPTION,
    kind::NAMED_VARIABLE_DESCRIPTION,
    kind::LOCAL_EVENT_DESCRIPTION,
    kind::NATIVE_FUNCTION_DESCRIPTION,
    kind::DISCONNECTED,
    kind::VARIABLES,
    kind::GET_VARIABLES,
    kind::SET_VARIABLES,
    kind::SET_BYTECODE,
    kind::RESET,
    kind::RUN,
    kind::PAUSE,
    kind::STEP,
    kind::STOP,
    kind::GET_EXECUTION_STATE,
    kind::EXECUTION_STATE_CHANGED,
    kind::ARRAY_ACCESS_OUT_OF_BOUNDS,
    kind::DIVISION_BY_ZERO,
    kind::EVENT_EXECUTION_KILLED,
    kind::NODE_SPECIFIC_ERROR,
];

/// A message type, biased towards the modelled ones so that their decoders get exercised.
fn any_kind() -> impl Strategy<Value = u16> {
    prop_oneof![
        3 => proptest::sample::select(MODELLED.to_vec()),
        1 => any::<u16>(),
    ]
}

/// A short string of arbitrary characters (at most 4 × 20 = 80 UTF-8 bytes).
fn text() -> impl Strategy<Value = String> {
    proptest::collection::vec(any::<char>(), 0..20).prop_map(|c| c.into_iter().collect())
}

fn header() -> impl Strategy<Value = DescriptionHeader> {
    (text(), any::<[u16; 7]>()).prop_map(|(name, v)| DescriptionHeader {
        name,
        protocol_version: v[0],
        bytecode_size: v[1],
        stack_size: v[2],
        variables_size: v[3],
        named_variable_count: v[4],
        local_event_count: v[5],
        native_function_count: v[6],
    })
}

fn native() -> impl Strategy<Value = NativeFunction> {
    let param = (any::<i16>(), text()).prop_map(|(size, name)| NativeParameter { size, name });
    (text(), text(), proptest::collection::vec(param, 0..6)).prop_map(
        |(name, description, parameters)| NativeFunction {
            name,
            description,
            parameters,
        },
    )
}

fn words<T: Arbitrary>(max: usize) -> impl Strategy<Value = Vec<T>> {
    proptest::collection::vec(any::<T>(), 0..=max)
}

/// Any message that fits in one frame.
fn any_message() -> impl Strategy<Value = Message> {
    let unknown_kind = (0x8000u16..=0xffff).prop_filter("modelled", |k| !MODELLED.contains(k));
    prop_oneof![
        any::<u16>().prop_map(|version| Message::ListNodes { version }),
        any::<u16>().prop_map(|version| Message::NodePresent { version }),
        any::<u16>().prop_map(|version| Message::GetDescription { version }),
        any::<(u16, u16)>()
            .prop_map(|(dest, version)| Message::GetNodeDescription { dest, version }),
        header().prop_map(Message::Description),
        (any::<u16>(), text())
            .prop_map(|(size, name)| Message::NamedVariableDescription { size, name }),
        (text(), text())
            .prop_map(|(name, description)| Message::LocalEventDescription { name, description }),
        native().prop_map(Message::NativeFunctionDescription),
        Just(Message::Disconnected),
        (any::<u16>(), words::<i16>(257))
            .prop_map(|(start, values)| Message::Variables { start, values }),
        any::<(u16, u16, u16)>().prop_map(|(dest, start, length)| Message::GetVariables {
            dest,
            start,
            length
        }),
        (any::<(u16, u16)>(), words::<i16>(256)).prop_map(|((dest, start), values)| {
            Message::SetVariables {
                dest,
                start,
                values,
            }
        }),
        (any::<(u16, u16)>(), words::<u16>(256))
            .prop_map(|((dest, start), words)| { Message::SetBytecode { dest, start, words } }),
        any::<u16>().prop_map(|dest| Message::Reset { dest }),
        any::<u16>().prop_map(|dest| Message::Run { dest }),
        any::<u16>().prop_map(|dest| Message::Pause { dest }),
        any::<u16>().prop_map(|dest| Message::Step { dest }),
        any::<u16>().prop_map(|dest| Message::Stop { dest }),
        any::<u16>().prop_map(|dest| Message::GetExecutionState { dest }),
        any::<(u16, u16)>().prop_map(|(pc, flags)| Message::ExecutionStateChanged {
            pc,
            flags: ExecutionFlags(flags)
        }),
        any::<(u16, u16, u16)>().prop_map(|(pc, size, index)| Message::ArrayAccessOutOfBounds {
            pc,
            size,
            index
        }),
        any::<u16>().prop_map(|pc| Message::DivisionByZero { pc }),
        any::<u16>().prop_map(|pc| Message::EventExecutionKilled { pc }),
        (any::<u16>(), text()).prop_map(|(pc, message)| Message::NodeSpecificError { pc, message }),
        (0u16..0x8000, words::<i16>(258)).prop_map(|(id, args)| Message::UserEvent { id, args }),
        (unknown_kind, words::<u8>(MAX_PAYLOAD_LEN))
            .prop_map(|(kind, payload)| Message::Unknown { kind, payload }),
    ]
    // A native function with long strings and many parameters can exceed one frame.
    .prop_filter("fits in one frame", |m| m.encode_payload().is_ok())
}

/// A mutation applied to a valid payload.
#[derive(Debug, Clone)]
enum Mutation {
    Truncate(usize),
    Append(u8),
    Flip(usize, u8),
}

/// A type and payload to decode: random bytes (short or long), or a valid message's payload
/// with one mutation, so that decoders see inputs close to valid ones.
fn kind_and_payload() -> impl Strategy<Value = (u16, Vec<u8>)> {
    let mutation = prop_oneof![
        any::<usize>().prop_map(Mutation::Truncate),
        any::<u8>().prop_map(Mutation::Append),
        any::<(usize, u8)>().prop_map(|(i, b)| Mutation::Flip(i, b)),
    ];
    let mangled = (any_message(), mutation).prop_map(|(m, mutation)| {
        let mut p = m.encode_payload().unwrap();
        match mutation {
            Mutation::Truncate(n) => p.truncate(n % (p.len() + 1)),
            Mutation::Append(b) => p.push(b),
            Mutation::Flip(i, b) if !p.is_empty() => {
                let i = i % p.len();
                p[i] ^= b;
            }
            Mutation::Flip(..) => {}
        }
        (m.kind(), p)
    });
    prop_oneof![
        (any_kind(), words::<u8>(12)),
        (any_kind(), words::<u8>(600)),
        mangled,
    ]
}

/// Everything a decoder yields for a stream: its frames, then the error it stopped on, if any.
fn drain(decoder: &mut FrameDecoder, out: &mut Vec<Frame>) -> Option<Error> {
    loop {
        match decoder.next_frame() {
            Ok(Some(f)) => out.push(f),
            Ok(None) => return None,
            Err(e) => return Some(e),
        }
    }
}

/// Feeds `bytes` cut at the given points (taken modulo the length) and drains after each chunk.
fn decode_chunked(bytes: &[u8], cuts: &[usize]) -> (Vec<Frame>, Option<Error>) {
    let mut cuts: Vec<usize> = cuts.iter().map(|c| c % (bytes.len() + 1)).collect();
    cuts.push(0);
    cuts.push(bytes.len());
    cuts.sort_unstable();
    let mut decoder = FrameDecoder::new();
    let mut frames = Vec::new();
    let mut error = None;
    for w in cuts.windows(2) {
        decoder.push(&bytes[w[0]..w[1]]);
        if let Some(e) = drain(&mut decoder, &mut frames) {
            error = Some(e);
            break;
        }
    }
    (frames, error)
}

fn decode_whole(bytes: &[u8]) -> (Vec<Frame>, Option<Error>) {
    let mut decoder = FrameDecoder::new();
    decoder.push(bytes);
    let mut frames = Vec::new();
    let error = drain(&mut decoder, &mut frames);
    (frames, error)
}

proptest! {
    #[test]
    fn message_decode_never_panics((kind, payload) in kind_and_payload()) {
        let _ = Message::decode(kind, &payload);
    }

    #[test]
    fn message_decode_is_canonical((kind, payload) in kind_and_payload()) {
        // Whatever decodes re-encodes to exactly the same type and bytes.
        if let Ok(m) = Message::decode(kind, &payload) {
            prop_assert_eq!(m.kind(), kind);
            prop_assert_eq!(m.encode_payload().unwrap(), payload);
        }
    }

    #[test]
    fn frame_decoder_never_panics(
        bytes in words::<u8>(2000),
        cuts in proptest::collection::vec(any::<usize>(), 0..40),
    ) {
        let mut cuts: Vec<usize> = cuts.iter().map(|c| c % (bytes.len() + 1)).collect();
        cuts.push(0);
        cuts.push(bytes.len());
        cuts.sort_unstable();
        let mut decoder = FrameDecoder::new();
        for w in cuts.windows(2) {
            decoder.push(&bytes[w[0]..w[1]]);
            loop {
                match decoder.next_frame() {
                    Ok(Some(f)) => {
                        prop_assert!(f.payload().len() <= MAX_PAYLOAD_LEN);
                        let _ = Message::from_frame(&f);
                    }
                    Ok(None) => break,
                    Err(e) => {
                        prop_assert!(
                            matches!(e, Error::PayloadTooLong { .. }),
                            "unexpected error {:?}",
                            e
                        );
                        break;
                    }
                }
            }
            // Memory stays bounded by one pending frame.
            prop_assert!(decoder.buffered() < 6 + MAX_PAYLOAD_LEN);
        }
        let _ = frame::decode_all(&bytes);
    }

    #[test]
    fn chunked_equals_whole_on_arbitrary_bytes(
        bytes in words::<u8>(1500),
        cuts in proptest::collection::vec(any::<usize>(), 0..20),
    ) {
        prop_assert_eq!(decode_chunked(&bytes, &cuts), decode_whole(&bytes));
    }

    #[test]
    fn chunked_equals_whole_on_valid_streams(
        messages in proptest::collection::vec((any::<u16>(), any_message()), 0..8),
        cuts in proptest::collection::vec(any::<usize>(), 0..20),
    ) {
        let mut stream = Vec::new();
        for (source, m) in &messages {
            stream.extend(m.encode(*source).unwrap());
        }
        let whole = frame::decode_all(&stream).unwrap();
        prop_assert_eq!(decode_chunked(&stream, &cuts), (whole.clone(), None));
        prop_assert_eq!(decode_whole(&stream), (whole.clone(), None));
        let decoded: Vec<(u16, Message)> = whole
            .iter()
            .map(|f| (f.source(), Message::from_frame(f).unwrap()))
            .collect();
        prop_assert_eq!(decoded, messages);
    }

    #[test]
    fn message_round_trip(m in any_message(), source in any::<u16>()) {
        let payload = m.encode_payload().unwrap();
        prop_assert!(payload.len() <= MAX_PAYLOAD_LEN);
        prop_assert_eq!(Message::decode(m.kind(), &payload).unwrap(), m.clone());
        let bytes = m.encode(source).unwrap();
        let frames = frame::decode_all(&bytes).unwrap();
        prop_assert_eq!(frames.len(), 1);
        prop_assert_eq!(frames[0].source(), source);
        prop_assert_eq!(Message::from_frame(&frames[0]).unwrap(), m);
    }

    #[test]
    fn set_bytecode_chunks_cover_the_words(
        dest in any::<u16>(),
        start in 0u16..2000,
        words in words::<u16>(1600),
    ) {
        let msgs = Message::set_bytecode(dest, start, &words).unwrap();
        let mut joined = Vec::new();
        let mut next = start;
        for m in &msgs {
            let Message::SetBytecode { dest: d, start: s, words: w } = m else {
                panic!("not SetBytecode: {m:?}");
            };
            prop_assert_eq!(*d, dest);
            prop_assert_eq!(*s, next);
            prop_assert!(w.len() <= 256);
            prop_assert!(m.encode(0).is_ok());
            next += w.len() as u16;
            joined.extend_from_slice(w);
        }
        prop_assert_eq!(joined, words);
    }
}
