// The signed-in user, for any component that offers actions by role.
import { createContext, useContext } from "react";
import type { Me } from "../../api/client";

export const SessionContext = createContext<Me | null>(null);

export function useMe(): Me | null {
  return useContext(SessionContext);
}
