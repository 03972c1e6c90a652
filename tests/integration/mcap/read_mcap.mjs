// An independent reader for vimu's MCAP bags: @mcap/core (indexed and streaming readers, CRCs
// checked; zstd and lz4 chunks by @foxglove/wasm-zstd and @foxglove/wasm-lz4, as Foxglove reads
// them) and @foxglove/rosmsg + @foxglove/rosmsg2-serialization (the ros2msg schemas parsed, the
// CDR decoded). Prints one JSON object: header, schemas, channels (with their metadata),
// statistics, every message decoded (image data as its length and SHA-256), the data-end CRC,
// record counts and chunk compressions.
// Usage: node read_mcap.mjs FILE.mcap
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import zstd from "@foxglove/wasm-zstd";
import decompressLZ4 from "@foxglove/wasm-lz4";
import { createHash } from "node:crypto";
import fs from "node:fs/promises";

const path = process.argv[2];
const handle = await fs.open(path, "r");
const size = (await handle.stat()).size;
const readable = {
  size: async () => BigInt(size),
  read: async (offset, length) => {
    const buffer = new Uint8Array(Number(length));
    await handle.read(buffer, 0, Number(length), Number(offset));
    return buffer;
  },
};

await zstd.isLoaded;
await decompressLZ4.isLoaded;
const decompressHandlers = {
  zstd: (buffer, size) => zstd.decompress(buffer, Number(size)),
  lz4: (buffer, size) => decompressLZ4(buffer, Number(size)),
};
const out = { schemas: [], channels: [], messages: {}, records: {}, compressions: {} };
const indexed = await McapIndexedReader.Initialize({ readable, decompressHandlers });
out.header = { profile: indexed.header.profile, library: indexed.header.library };
const readers = new Map();
for (const schema of indexed.schemasById.values()) {
  const text = new TextDecoder().decode(schema.data);
  out.schemas.push({ id: schema.id, name: schema.name, encoding: schema.encoding, fields: parse(text, { ros2: true })[0].definitions.map((d) => d.name) });
  readers.set(schema.id, new MessageReader(parse(text, { ros2: true })));
}
for (const channel of indexed.channelsById.values()) {
  out.channels.push({ id: channel.id, schema_id: channel.schemaId, topic: channel.topic, schema: indexed.schemasById.get(channel.schemaId).name,
    encoding: channel.messageEncoding, metadata: Object.fromEntries(channel.metadata) });
}
const stats = indexed.statistics;
out.statistics = { messages: Number(stats.messageCount), chunks: stats.chunkCount, channels: stats.channelCount, schemas: stats.schemaCount };
out.chunk_indexes = indexed.chunkIndexes.length;
let previous = -1n;
out.time_ordered = true;
for await (const m of indexed.readMessages({ validateCrcs: true })) {
  if (m.logTime < previous) out.time_ordered = false;
  previous = m.logTime;
  const channel = indexed.channelsById.get(m.channelId);
  const value = readers.get(channel.schemaId).readMessage(m.data);
  const stamp = value.header?.stamp;
  let row;
  if (value.data !== undefined) {
    row = { sec: stamp.sec, nanosec: stamp.nanosec, frame_id: value.header.frame_id, width: value.width, height: value.height, encoding: value.encoding,
      step: value.step, is_bigendian: value.is_bigendian, bytes: value.data.length, sha256: createHash("sha256").update(value.data).digest("hex") };
  } else if (value.angular_velocity !== undefined) {
    row = { sec: stamp.sec, nanosec: stamp.nanosec, frame_id: value.header.frame_id, w: [value.angular_velocity.x, value.angular_velocity.y, value.angular_velocity.z],
      a: [value.linear_acceleration.x, value.linear_acceleration.y, value.linear_acceleration.z], oc0: value.orientation_covariance[0],
      wc: Array.from(value.angular_velocity_covariance), ac: Array.from(value.linear_acceleration_covariance) };
  } else if (value.transforms !== undefined) {
    row = { transforms: value.transforms.map((t) => ({ sec: t.header.stamp.sec, nanosec: t.header.stamp.nanosec, parent: t.header.frame_id, child: t.child_frame_id,
      t: [t.transform.translation.x, t.transform.translation.y, t.transform.translation.z],
      q: [t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z, t.transform.rotation.w] })) };
  } else {
    const p = value.pose.position, q = value.pose.orientation;
    row = { sec: stamp.sec, nanosec: stamp.nanosec, frame_id: value.header.frame_id, p: [p.x, p.y, p.z], q: [q.x, q.y, q.z, q.w] };
  }
  row.log_time = m.logTime.toString();
  (out.messages[channel.topic] ??= []).push(row);
}
// The streaming reader walks every record from the magic to the footer.
const stream = new McapStreamReader({ validateCrcs: true, decompressHandlers });
stream.append(await fs.readFile(path));
for (let record; (record = stream.nextRecord()); ) {
  out.records[record.type] = (out.records[record.type] ?? 0) + 1;
  if (record.type === "DataEnd") out.data_end_crc = record.dataSectionCrc;
  if (record.type === "Chunk") out.compressions[record.compression] = (out.compressions[record.compression] ?? 0) + 1;
}
out.stream_done = stream.done();
console.log(JSON.stringify(out));
