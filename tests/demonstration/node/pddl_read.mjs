// Reads a PDDL domain and its problem with pddl-workspace's parsers (the VS
// Code PDDL extension's, nobody's here) and prints what they found, as one
// JSON object: the test compares it with what sg learn meant to write.
//   node pddl_read.mjs DOMAIN.pddl PROBLEM.pddl
import { readFileSync } from 'fs';
import pkg from 'pddl-workspace';

const { parser } = pkg;
const [domainFile, problemFile] = process.argv.slice(2);
try {
  const domain = parser.PddlDomainParser.parseText(readFileSync(domainFile, 'utf8'));
  if (!domain) throw new Error(`${domainFile}: not a PDDL domain`);
  const problem = await parser.PddlProblemParser.parseText(readFileSync(problemFile, 'utf8'));
  if (!problem) throw new Error(`${problemFile}: not a PDDL problem`);
  const out = {
    domain: domain.name,
    requirements: domain.getRequirements(),
    types: domain.getTypes(),
    predicates: domain.getPredicates().map((p) => p.name),
    actions: domain.getActions().map((a) => ({
      name: a.name,
      parameters: a.parameters.map((p) => `${p.name}:${p.type}`),
      precondition: a.preCondition?.getText() ?? null,
      effect: a.effect?.getText() ?? null,
    })),
    problem: problem.name,
    problemDomain: problem.domainName,
    objects: Object.fromEntries(domain.getTypes().map((t) => [t, problem.getObjects(t)])),
    init: problem.getInits().map((i) => i.getVariableName()),
  };
  console.log(JSON.stringify(out));
} catch (e) {
  console.error(`pddl_read.mjs: ${e.message}`);
  process.exit(1);
}
