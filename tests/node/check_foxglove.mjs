// Checks MCAP logs the way Foxglove Studio opens them: every channel goes through the `parseChannel` and
// `parseJsonSchema` functions of `@foxglove/studio-base` 1.48.0, taken at run time from the package's own
// MCAP worker bundle (the package publishes them only inside its webpack assets; nothing of theirs is
// copied here). A channel whose schema throws is one Foxglove drops ("Error in topic ..."). For a channel
// that parses, every message is decoded with the parser's own `deserialize`, and each of its fields must be
// one the parsed datatypes declare, at the same path and of a matching kind, or Foxglove's panels cannot
// find it.
//
// Usage: node check_foxglove.mjs FILE.mcap...
// Prints one JSON object per file: {file, channels: [{topic, schema, ok, error, fields, messages,
// unknown_fields}]}; exits 1 if any channel is dropped or any message has a field the schema lacks.

import { readFileSync, readdirSync, openSync, readSync, fstatSync, closeSync } from "node:fs";
import { createRequire } from "node:module";
import { dirname, join } from "node:path";
import { McapIndexedReader } from "@mcap/core";
import { decompress } from "fzstd";

const require = createRequire(import.meta.url);
const base64 = require("@protobufjs/base64");

const EXPECTED_VERSION = "1.48.0";
const JSON_SCHEMA_MODULE = ";// CONCATENATED MODULE: ../mcap-support/src/parseJsonSchema.ts";
const CHANNEL_MODULE = ";// CONCATENATED MODULE: ../mcap-support/src/parseChannel.ts";
const NEXT_MODULE = ";// CONCATENATED MODULE: ";

/** Foxglove's `parseChannel` (with its `parseJsonSchema`), from the installed package's MCAP worker. */
function loadFoxgloveParser() {
  const packageJson = require.resolve("@foxglove/studio-base/package.json");
  const version = JSON.parse(readFileSync(packageJson, "utf8")).version;
  if (version !== EXPECTED_VERSION) {
    throw new Error(`@foxglove/studio-base is ${version}, the check is written for ${EXPECTED_VERSION}`);
  }
  const assets = join(dirname(packageJson), "assets");
  // The smallest bundle holding both modules is the MCAP worker chunk (about 170 kB of the 56 MB).
  const candidates = readdirSync(assets)
    .filter((name) => name.endsWith(".js"))
    .map((name) => join(assets, name))
    .sort((a, b) => fstatSize(a) - fstatSize(b));
  for (const path of candidates) {
    const text = readFileSync(path, "utf8");
    const jsonSchema = moduleText(text, JSON_SCHEMA_MODULE);
    const channel = moduleText(text, CHANNEL_MODULE);
    if (jsonSchema && channel) {
      // `base64` is the bundle's `@protobufjs/base64`. The other encodings' helpers, which the module
      // text imports through webpack, are never reached for `json` channels: an empty stand-in serves.
      const webpackRequire = Object.assign(() => ({}), { n: (module) => () => module });
      const factory = new Function(
        "base64",
        "__webpack_require__",
        `"use strict";\n${jsonSchema}\n${channel}\nreturn { parseChannel, parseJsonSchema };`,
      );
      return { ...factory(base64, webpackRequire), source: path };
    }
  }
  throw new Error(`no bundle in ${assets} holds parseJsonSchema.ts and parseChannel.ts`);
}

function fstatSize(path) {
  const fd = openSync(path, "r");
  try {
    return fstatSync(fd).size;
  } finally {
    closeSync(fd);
  }
}

function moduleText(text, marker) {
  const start = text.indexOf(marker);
  if (start < 0) return undefined;
  const end = text.indexOf(NEXT_MODULE, start + marker.length);
  return text.slice(start, end < 0 ? undefined : end);
}

function fileReadable(path) {
  const fd = openSync(path, "r");
  const size = BigInt(fstatSync(fd).size);
  return {
    size: async () => size,
    read: async (offset, length) => {
      const buffer = new Uint8Array(Number(length));
      readSync(fd, buffer, 0, buffer.length, Number(offset));
      return buffer;
    },
    close: () => closeSync(fd),
  };
}

const decompressHandlers = {
  zstd: (data, size) => decompress(data, new Uint8Array(Number(size))),
};

/** Fields of `value` that the datatype `typeName` does not declare, as dotted paths. */
function unknownFields(value, typeName, datatypes, path, found) {
  const datatype = datatypes.get(typeName);
  if (datatype == undefined || value == undefined || typeof value !== "object") return;
  // An object the schema leaves open (a map, the terrain model): Foxglove lists no fields of it, and
  // shows it whole in its Raw Messages panel.
  if (datatype.definitions.length === 0) return;
  for (const [key, fieldValue] of Object.entries(value)) {
    const fieldPath = path.concat(key);
    const field = datatype.definitions.find((definition) => definition.name === key && !definition.isConstant);
    if (field == undefined) {
      found.add(fieldPath.join("."));
      continue;
    }
    const items = field.isArray ? (Array.isArray(fieldValue) ? fieldValue : [fieldValue]) : [fieldValue];
    if (field.isArray && !Array.isArray(fieldValue) && !(fieldValue instanceof Uint8Array)) {
      found.add(`${fieldPath.join(".")} (not an array)`);
      continue;
    }
    if (field.isArray && fieldValue instanceof Uint8Array) continue;
    for (const item of items) {
      if (!matchesKind(field, item)) {
        found.add(`${fieldPath.join(".")} (${item === null ? "null" : typeof item} where ${field.type})`);
      } else if (field.isComplex) {
        unknownFields(item, field.type, datatypes, fieldPath, found);
      }
    }
  }
}

function matchesKind(field, value) {
  if (field.isComplex) return value !== null && typeof value === "object" && !Array.isArray(value);
  switch (field.type) {
    case "bool":
      return typeof value === "boolean";
    case "string":
      return typeof value === "string";
    case "float64":
    case "uint32":
      return typeof value === "number";
    default:
      return true;
  }
}

async function checkFile(parser, path) {
  const readable = fileReadable(path);
  try {
    const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
    const channels = new Map();
    for (const channel of reader.channelsById.values()) {
      const schema = reader.schemasById.get(channel.schemaId);
      const report = {
        topic: channel.topic,
        schema: schema?.name,
        ok: true,
        error: undefined,
        fields: [],
        messages: 0,
        unknown_fields: [],
      };
      try {
        report.parsed = parser.parseChannel({ messageEncoding: channel.messageEncoding, schema });
        const root = report.parsed.datatypes.get(schema?.name);
        report.fields = (root?.definitions ?? []).filter((field) => !field.isConstant).map((field) => field.name);
      } catch (error) {
        report.ok = false;
        report.error = error.message;
      }
      report.unknown = new Set();
      channels.set(channel.id, report);
    }
    for await (const message of reader.readMessages()) {
      const report = channels.get(message.channelId);
      if (report?.parsed == undefined) continue;
      report.messages += 1;
      let value;
      try {
        value = report.parsed.deserialize(message.data);
      } catch (error) {
        report.unknown.add(`message does not decode: ${error.message}`);
        continue;
      }
      unknownFields(value, report.schema, report.parsed.datatypes, [], report.unknown);
    }
    const list = [...channels.values()].map(({ parsed, unknown, ...report }) => ({
      ...report,
      unknown_fields: [...unknown].sort().slice(0, 20),
    }));
    return { file: path, channels: list };
  } finally {
    readable.close();
  }
}

const files = process.argv.slice(2);
if (files.length === 0) {
  console.error("usage: node check_foxglove.mjs FILE.mcap...");
  process.exit(2);
}
const parser = loadFoxgloveParser();
let failed = false;
for (const file of files) {
  const result = await checkFile(parser, file);
  for (const channel of result.channels) {
    if (!channel.ok || channel.unknown_fields.length > 0) failed = true;
  }
  console.log(JSON.stringify(result));
}
process.exit(failed ? 1 : 0);
