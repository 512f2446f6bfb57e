// TypeScript declarations of kplan_client.js. The message types are
// generated from the .proto files when the package is packed (types/, by
// proto-loader-gen-types): `v1.CopsRequest` is what a request may hold
// (every field optional), `v1.Summary__Output` what a response holds (with
// the loader's options: enums as names, 64-bit integers as numbers,
// defaults filled in).
import * as grpc from '@grpc/grpc-js';
import type * as v1 from './types/kplan/v1';

export { grpc, v1 };
export type { ProtoGrpcType } from './types/planner';

/** TLS options: none of them (and no `tls: true`) means plaintext. */
export interface TlsOptions {
  /** PEM CA certificates to verify the server with (unset: the system's roots). */
  caFile?: string;
  /** PEM client certificate and its key, for mutual TLS (together). */
  certFile?: string;
  keyFile?: string;
  /** The name to check the server's certificate against, instead of the address's host. */
  serverName?: string;
  /** true: TLS even without the options above; false: plaintext only. */
  tls?: boolean;
}

export type GridActions = 4 | 5 | 8 | 9;

export interface CopsOptions {
  /** Sequences to ask for (budget.maxResults), default 10. */
  k?: number;
  /** 'paper' (Algorithm 1, the default) or 'exact' (certified order). */
  mode?: 'paper' | 'exact';
  progressIntervalMs?: number;
  /** Node expansion budget: a search that reaches it ends normally, STOP_REASON_NODE_LIMIT. */
  maxNodes?: number;
  /** Memory budget: a search that would exceed it ends normally, STOP_REASON_MEMORY_LIMIT. */
  maxMemoryBytes?: number;
  /** Repeat the action names in every solution (they are in the summary once). */
  includeActionNames?: boolean;
}

/** The Cops call: a readable object stream of responses; `for await` yields them typed. */
export interface CopsCall extends grpc.ClientReadableStream<v1.CopsResponse__Output> {
  [Symbol.asyncIterator](): AsyncIterableIterator<v1.CopsResponse__Output>;
}

/** The stop reasons of a search that ended on its budget: status OK. */
export const BUDGET_STOPS: readonly v1.StopReason__Output[];
/** The folder the .proto files were loaded from. */
export const PROTO_DIR: string;
/** The .proto files loaded, relative to PROTO_DIR ('kplan/v1/planner.proto', ...). */
export const PROTO_FILES: readonly string[];
/** The options of protoLoader.loadSync, which the message types describe. */
export const LOADER_OPTIONS: Readonly<Record<string, unknown>>;

/** The paper's evaluation-1 room: size x size, start (1,1), goal (size,size). */
export function eval1Room(size?: number, actions?: GridActions): v1.Automaton;
/** A grid world on a MovingAI map (the text of a .map file); cells are [x, y], 1-based. */
export function mapWorld(mapText: string, start: [number, number], goal: [number, number],
                         actions?: GridActions, horizon?: number): v1.Automaton;
/** A CopsRequest for the k simplest optimal sequences under BDM with the named table. */
export function copsRequest(automaton: v1.Automaton, table: string,
                            options?: CopsOptions): v1.CopsRequest;
/** True if the search stopped at its node or memory budget (its solutions are valid). */
export function stoppedOnBudget(summary: v1.Summary__Output): boolean;
/** `preferred` if a table with the alphabet has that name, else the first by name; null if none. */
export function pickTable(tables: v1.TableInfo__Output[], alphabet: number,
                          preferred?: string): string | null;
/** Credentials and channel options for a client of your own. */
export function channelCredentials(tls?: TlsOptions):
    { credentials: grpc.ChannelCredentials; options: grpc.ChannelOptions };

/** One channel to a kplan-server; unary methods return promises. */
export class PlannerClient {
  constructor(address: string, tls?: TlsOptions);
  readonly address: string;
  /** The plain grpc-js client, for every RPC of kplan.v1.Planner. */
  readonly stub: v1.PlannerClient;
  close(): void;
  unary<Response = unknown>(method: string, request: object,
                            timeoutSeconds?: number): Promise<Response>;
  listTables(timeoutSeconds?: number): Promise<v1.TableInfo__Output[]>;
  serverInfo(timeoutSeconds?: number): Promise<v1.GetServerInfoResponse__Output>;
  estimateComplexity(request: v1.EstimateComplexityRequest,
                     timeoutSeconds?: number): Promise<v1.EstimateComplexityResponse__Output>;
  /** Starts a Cops call; timeoutSeconds is its deadline. */
  cops(request: v1.CopsRequest, timeoutSeconds?: number): CopsCall;
}

/** A PlannerClient for the kplan-server at `address` ('host:port'). */
export function connect(address: string, tls?: TlsOptions): PlannerClient;
