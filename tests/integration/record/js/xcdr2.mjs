// A small XCDR2 reader of this test's own, written from the OMG DDS-XTypes 1.3 encoding rules (section 7.4.3.5,
// "Encoding (serialization) rules" and 7.4.3.4 for the DHEADER), driven by the definitions @foxglove/omgidl-parser
// returns. It exists because @foxglove/omgidl-serialization 1.0.3 (the newest version on npm) reads a sequence
// of structs inside an appendable struct without the DHEADER that XCDR2 puts in front of it (see
// docs/recording.md); check.mjs uses the library for everything else and this reader for those members, and
// cross-checks the two on every member both decode.
//
// Covered, because the usvt IDL uses it: encapsulations CDR2 and D_CDR2 (0x0006-0x0009, both byte orders);
// @final and @appendable structs; enums (32 bit); primitives; bounded strings; fixed arrays and sequences of
// primitives (no DHEADER) and of structs, enums or strings (DHEADER). Not covered (throws): @mutable structs
// (PL_CDR2 member headers), structs without an extensibility annotation, unions, optional members,
// wchar/wstring.

const PRIMITIVE_SIZE = {
  bool: 1, int8: 1, uint8: 1, char: 1, byte: 1, octet: 1,
  int16: 2, uint16: 2,
  int32: 4, uint32: 4, float32: 4,
  int64: 8, uint64: 8, float64: 8,
};

export class Xcdr2Reader {
  /** definitions: the array @foxglove/omgidl-parser's parseIDL() returns for a schema. */
  constructor(definitions) {
    this.byName = new Map(definitions.map((d) => [d.name, d]));
  }

  /** Decodes one serialized sample (4-byte encapsulation header, then the body) as struct `rootName`. */
  read(rootName, bytes) {
    const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    const kind = view.getUint16(0, false);
    if (kind < 0x0006 || kind > 0x0009) {
      throw new Error(`encapsulation 0x${kind.toString(16)} is not CDR2/D_CDR2 (only those are covered)`);
    }
    // Even kinds are big endian, odd ones little endian; alignment counts from the end of the 4-byte header.
    const cursor = { view, little: (kind & 1) === 1, pos: 4, origin: 4, end: bytes.byteLength };
    return this.#struct(this.#definition(rootName), cursor);
  }

  #definition(name) {
    const def = this.byName.get(name);
    if (def === undefined) throw new Error(`type ${name} is not in the schema`);
    return def;
  }

  #struct(def, c) {
    if (def.aggregatedKind !== "struct") throw new Error(`${def.name}: ${def.aggregatedKind} is not covered`);
    const ann = def.annotations ?? {};
    if ("mutable" in ann) throw new Error(`${def.name}: @mutable is not covered`);
    // IDL compilers differ in the default extensibility (Cyclone's idlc: final), so it must be explicit.
    // @appendable members follow a DHEADER (their byte length); trailing members the reader's type does not
    // have are skipped by jumping to its end.
    if (!("final" in ann) && !("appendable" in ann)) throw new Error(`${def.name}: extensibility not annotated`);
    const appendable = "appendable" in ann;
    const end = appendable ? this.#dheader(c) : undefined;
    const out = {};
    for (const field of def.definitions) {
      if (field.isConstant === true) continue;
      if (field.isOptional === true) throw new Error(`${def.name}.${field.name}: @optional is not covered`);
      if (end !== undefined && c.pos >= end) break; // a shorter (older) writer type: the rest is absent
      out[field.name] = this.#member(field, c);
    }
    if (end !== undefined) c.pos = end;
    return out;
  }

  #member(field, c) {
    if (field.isArray !== true) return this.#single(field, c);
    const primitive = field.isComplex !== true && field.type !== "string" && field.enumType === undefined;
    if (field.arrayLengths !== undefined) {
      // Fixed array: a DHEADER unless the elements are primitive, then the elements.
      if (!primitive) this.#dheader(c);
      return this.#nested(field, field.arrayLengths, c);
    }
    // Sequence: a DHEADER unless the elements are primitive, then the uint32 length, then the elements.
    if (!primitive) this.#dheader(c);
    const length = this.#uint32(c);
    return this.#nested(field, [length], c);
  }

  #nested(field, lengths, c) {
    const [n, ...rest] = lengths;
    const items = [];
    for (let i = 0; i < n; ++i) items.push(rest.length > 0 ? this.#nested(field, rest, c) : this.#single(field, c));
    return items;
  }

  #single(field, c) {
    if (field.isComplex === true) return this.#struct(this.#definition(field.type), c);
    if (field.type === "string") {
      const length = this.#uint32(c); // includes the terminating NUL
      const text = new TextDecoder().decode(new Uint8Array(c.view.buffer, c.view.byteOffset + c.pos, Math.max(0, length - 1)));
      this.#advance(c, length);
      return text;
    }
    return this.#primitive(field.type, c);
  }

  #primitive(type, c) {
    const size = PRIMITIVE_SIZE[type];
    if (size === undefined) throw new Error(`type ${type} is not covered`);
    this.#align(c, Math.min(size, 4)); // XCDR2: 8-byte types are aligned to 4
    const at = c.pos;
    this.#advance(c, size);
    const { view, little } = c;
    switch (type) {
      case "bool": return view.getUint8(at) !== 0;
      case "int8": return view.getInt8(at);
      case "uint8": case "char": case "byte": case "octet": return view.getUint8(at);
      case "int16": return view.getInt16(at, little);
      case "uint16": return view.getUint16(at, little);
      case "int32": return view.getInt32(at, little);
      case "uint32": return view.getUint32(at, little);
      case "float32": return view.getFloat32(at, little);
      case "int64": return view.getBigInt64(at, little);
      case "uint64": return view.getBigUint64(at, little);
      case "float64": return view.getFloat64(at, little);
    }
    throw new Error(`type ${type} is not covered`);
  }

  #dheader(c) {
    const size = this.#uint32(c);
    const end = c.pos + size;
    if (end > c.end) throw new Error(`DHEADER at ${c.pos - 4} claims ${size} bytes, ${c.end - c.pos} left`);
    return end;
  }

  #uint32(c) {
    return this.#primitive("uint32", c);
  }

  #align(c, n) {
    const misalign = (c.pos - c.origin) % n;
    if (misalign !== 0) this.#advance(c, n - misalign);
  }

  #advance(c, n) {
    if (c.pos + n > c.end) throw new Error(`sample ends at ${c.end}, needed ${c.pos + n}`);
    c.pos += n;
  }
}
