// Compares Tessera's outcome on each corpus file (CORPUS/<file>.tessera.json, tests/support/gltf_corpus.h)
// with the Khronos validator's messages (VALIDATOR.json, validate_gltf.mjs):
//  - a file with a validator ERROR (severity 0) that the allowlist does not excuse must be refused;
//  - a file with no such error must load, unless the allowlist lists Tessera's refusal as deliberate.
// The allowlist (ALLOWLIST.json) holds the deliberate differences, each with its reason:
//   "ignore":  [{"code"?, "pointer"?, "message"?, "reason"}]  validator errors Tessera does not act on: a
//              part of the file the loader does not read, or a rule docs/scene-and-lighting.md relaxes.
//              code is a validator code or a list of them; pointer a JSON-pointer prefix, in whole
//              segments, "*" matching any one; message a regular expression on the validator's message.
//   "refuses": [{"tessera", "code"?, "pointer"?, "message"?, "reason"}]  refusals of files the validator
//              passes: tessera is a regular expression on Tessera's message; code/pointer/message, if
//              given, describe a validator message (any severity) that the file must also have.
// Prints the disagreements grouped by validator code (file, pointer, message, Tessera's outcome) and writes
// them all to OUT.json; exits 1 if there is any.
// usage: node gltf_oracle_check.mjs CORPUS VALIDATOR.json ALLOWLIST.json [OUT.json]
import { existsSync, readFileSync, writeFileSync } from "node:fs";
import path from "node:path";

const [corpus, validatorJson, allowlistJson, out] = process.argv.slice(2);
if (!allowlistJson) {
    console.error("usage: node gltf_oracle_check.mjs CORPUS VALIDATOR.json ALLOWLIST.json [OUT.json]");
    process.exit(2);
}
const validation = JSON.parse(readFileSync(validatorJson, "utf8"));
const allowlist = JSON.parse(readFileSync(allowlistJson, "utf8"));
const compile = (a) => ({ ...a, codes: a.code && [a.code].flat(), re: a.message && new RegExp(a.message) });
const ignore = (allowlist.ignore ?? []).map(compile);
const refuses = (allowlist.refuses ?? []).map((a) => ({ ...compile(a), tesseraRe: new RegExp(a.tessera) }));
for (const a of [...ignore, ...refuses])
    if (!a.reason) throw new Error(`allowlist entry without a reason: ${JSON.stringify(a)}`);

// Whether pointer lies under prefix: whole segments, "*" matches any one.
function under(pointer, prefix) {
    if (prefix === undefined || prefix === "") return true;
    const p = pointer.split("/"), q = prefix.split("/");
    if (q.length > p.length) return false;
    return q.every((s, i) => s === "*" || s === p[i]);
}
const matches = (a, m) =>
    (!a.codes || a.codes.includes(m.code)) && under(m.pointer, a.pointer) && (!a.re || a.re.test(m.message));
const constrains = (a) => a.codes || a.pointer !== undefined || a.re;

const used = new Map();  // allowlist entry -> times it excused something
const use = (a) => used.set(a, (used.get(a) ?? 0) + 1);
const gaps = [];         // validator errors in files Tessera accepted
const refusals = [];     // files without an unexcused validator error that Tessera refused
const unjudged = [];     // files the validator crashed on
let agreeRefused = 0, agreeLoaded = 0;
const names = Object.keys(validation.files).sort();
for (const file of names) {
    const result = validation.files[file];
    const outcomeFile = path.join(corpus, file + ".tessera.json");
    if (!existsSync(outcomeFile)) throw new Error(`${file}: no Tessera outcome (${outcomeFile})`);
    const outcome = JSON.parse(readFileSync(outcomeFile, "utf8"));
    const tessera = outcome.loaded ? "accepted" : `refused: ${outcome.error}`;
    if (result.crashed) {
        unjudged.push({ file, test: outcome.test, validator: result.crashed, tessera });
        continue;
    }
    const errors = result.messages.filter((m) => m.severity === 0);
    const unexcused = errors.filter((m) => {
        const a = ignore.find((a) => matches(a, m));
        if (a) use(a);
        return !a;
    });
    if (unexcused.length > 0) {
        if (!outcome.loaded) ++agreeRefused;
        else for (const m of unexcused) gaps.push({ code: m.code, file, test: outcome.test, pointer: m.pointer, message: m.message, tessera });
        continue;
    }
    if (outcome.loaded) {
        ++agreeLoaded;
        continue;
    }
    const a = refuses.find(
        (a) => a.tesseraRe.test(outcome.error) && (!constrains(a) || result.messages.some((m) => matches(a, m))));
    if (a) {
        use(a);
        ++agreeRefused;
        continue;
    }
    refusals.push({ file, test: outcome.test, excused: [...new Set(errors.map((m) => m.code))], tessera });
}

const byCode = new Map();
for (const g of gaps) byCode.set(g.code, [...(byCode.get(g.code) ?? []), g]);
const kPrinted = 60;  // refusals printed; OUT.json has them all
console.log(`glTF-Validator ${validation.validator}: ${names.length} files, ${agreeRefused} refused by both, ` +
            `${agreeLoaded} loaded with no validator error, ${gaps.length} validator errors in files Tessera ` +
            `accepted (${new Set(gaps.map((g) => g.file)).size} files), ${refusals.length} files refused without ` +
            `a validator error, ${unjudged.length} the validator crashed on`);
// One line per (code, pointer with its indices as N): an example file, and how many more there are.
const pattern = (pointer) => pointer.replace(/\/\d+(?=\/|$)/g, "/N");
for (const [code, list] of [...byCode].sort((x, y) => y[1].length - x[1].length)) {
    console.log(`\nLOADER GAP ${code}: ${list.length} error(s) in ${new Set(list.map((g) => g.file)).size} file(s) Tessera accepted`);
    const byPointer = new Map();
    for (const g of list) byPointer.set(pattern(g.pointer), [...(byPointer.get(pattern(g.pointer)) ?? []), g]);
    for (const [, same] of byPointer) {
        const g = same[0], files = new Set(same.map((x) => x.file)).size;
        console.log(`  ${g.file}  ${g.pointer}  ${g.message.slice(0, 300)}  [Tessera: ${g.tessera}]` +
                    (files > 1 ? `  (+${files - 1} more file(s))` : ""));
    }
}
if (refusals.length) {
    console.log(`\nREFUSED WITHOUT A VALIDATOR ERROR: ${refusals.length} file(s)`);
    for (const r of refusals.slice(0, kPrinted))
        console.log(`  ${r.file}  [Tessera: ${r.tessera}]` + (r.excused.length ? `  (allowlisted errors: ${r.excused.join(", ")})` : ""));
    if (refusals.length > kPrinted) console.log(`  ... and ${refusals.length - kPrinted} more`);
}
if (unjudged.length) {
    console.log(`\nno verdict (the validator crashed; not counted):`);
    for (const u of unjudged) console.log(`  ${u.file}  ${u.validator}  [Tessera: ${u.tessera}]`);
}
const unused = [...ignore, ...refuses].filter((a) => !used.has(a));
if (unused.length) {
    console.log(`\nallowlist entries that excused nothing in this corpus:`);
    for (const a of unused)
        console.log(`  ${JSON.stringify({ code: a.code, pointer: a.pointer, message: a.message, tessera: a.tessera })}`);
}
if (out) writeFileSync(out, JSON.stringify({ gaps, refusals, unjudged }, null, 1) + "\n");
const failed = gaps.length + refusals.length > 0;
console.log(failed ? `\nFAIL: Tessera disagrees with the validator (all of it: ${out ?? "run with OUT.json"})`
                   : `\nTessera agrees with the validator on every file`);
process.exit(failed ? 1 : 0);
