// The signed-in user in the top bar: their account page, the users page for admins, signing out.
import { useRef } from "react";
import { api, type Me } from "../../api/client";
import { can } from "../../lib/perms";

export function UserMenu(props: { me: Me; onSignedOut: () => void }): React.JSX.Element {
  const { user } = props.me;
  const menu = useRef<HTMLDetailsElement>(null);
  const close = (): void => {
    if (menu.current) menu.current.open = false; // a choice closes the menu
  };
  const signOut = async (): Promise<void> => {
    await api.DELETE("/api/session");
    props.onSignedOut();
  };
  return (
    <details className="user-menu" ref={menu}>
      <summary aria-label="user menu">
        {user.name} <span className="muted">({user.role})</span>
      </summary>
      <div className="menu" role="menu" onClick={close}>
        <a role="menuitem" href="#/account">
          Account and API tokens
        </a>
        {can(props.me, "admin") && (
          <a role="menuitem" href="#/admin">
            Users
          </a>
        )}
        <button role="menuitem" type="button" onClick={() => void signOut()}>
          Sign out
        </button>
      </div>
    </details>
  );
}
